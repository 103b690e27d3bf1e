#pragma once
// The adhesion-law table (as LAMMPS's granular sub-model table, one slot):
// one row per law, X(id, name, Piece). Everything the engine needs of a law
// is in its piece (contact/pieces.hpp, the AdhesionPiece concept): the force
// from a ContactContext, its interaction range as a function of the radii
// (none for the constant-force law), its history width, how it is made from
// AdhesionParameters and when it vanishes. The enum, the names and the
// runtime -> template dispatch are generated from the rows, so adding a law
// is one piece plus one row here (its scene parameters and CLI flag are the
// next slice of issue 20).

#include <stdexcept>
#include <string_view>

#include "dem/contact/pieces.hpp"

namespace granrheo::dem::contact {

#define GRANRHEO_ADHESION_LAWS(X)                          \
  X(kConstant, "constant", ConstantAdhesion)               \
  X(kRangedConstantForTests, "ranged-constant-test", RangedConstantAdhesionForTests)

enum class AdhesionLaw {
#define GRANRHEO_ADHESION_ENUM(id, name, Piece) id,
  GRANRHEO_ADHESION_LAWS(GRANRHEO_ADHESION_ENUM)
#undef GRANRHEO_ADHESION_ENUM
};

#define GRANRHEO_ADHESION_CHECK(id, name, Piece) \
  static_assert(AdhesionPiece<Piece>, "adhesion row " name ": the piece does not satisfy AdhesionPiece");
GRANRHEO_ADHESION_LAWS(GRANRHEO_ADHESION_CHECK)
#undef GRANRHEO_ADHESION_CHECK

inline constexpr std::string_view AdhesionLawName(AdhesionLaw law) {
  switch (law) {
#define GRANRHEO_ADHESION_NAME(id, name, Piece) \
  case AdhesionLaw::id:                         \
    return name;
    GRANRHEO_ADHESION_LAWS(GRANRHEO_ADHESION_NAME)
#undef GRANRHEO_ADHESION_NAME
  }
  return "?";
}

// Calls f once with the piece of `law` made from p, or with NoAdhesion when
// the law vanishes at p (unless `keep_vanishing`: tests run the adhesive
// kernel at f0 = 0). The one runtime switch, outside the force loop.
template <class F>
void VisitAdhesion(AdhesionLaw law, const AdhesionParameters& p, bool keep_vanishing, F&& f) {
  switch (law) {
#define GRANRHEO_ADHESION_VISIT(id, name, Piece)      \
  case AdhesionLaw::id:                               \
    if (!keep_vanishing && Piece::Vanishes(p))        \
      f(NoAdhesion{});                                \
    else                                              \
      f(Piece::Make(p));                              \
    return;
    GRANRHEO_ADHESION_LAWS(GRANRHEO_ADHESION_VISIT)
#undef GRANRHEO_ADHESION_VISIT
  }
  throw std::invalid_argument("VisitAdhesion: unknown adhesion law");
}

}  // namespace granrheo::dem::contact
