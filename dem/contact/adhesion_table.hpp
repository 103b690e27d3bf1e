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
#include <type_traits>
#include <utility>

#include "dem/contact/pieces.hpp"

namespace granrheo::dem::contact {

// X(id, name, Piece): the rows a scene may choose (--adhesion-law), then a
// row that exists for tests only.
#define GRANRHEO_ADHESION_LAWS(X)                \
  X(kConstant, "constant", ConstantAdhesion)     \
  X(kDmt, "dmt", DmtAdhesion)                    \
  X(kJkr, "jkr", JkrAdhesion)                    \
  X(kCapillary, "capillary", CapillaryAdhesion)
#define GRANRHEO_ADHESION_LAWS_FOR_TESTS(X) \
  X(kRangedConstantForTests, "ranged-constant-test", RangedConstantAdhesionForTests)
#define GRANRHEO_ALL_ADHESION_LAWS(X) GRANRHEO_ADHESION_LAWS(X) GRANRHEO_ADHESION_LAWS_FOR_TESTS(X)

enum class AdhesionLaw {
#define GRANRHEO_ADHESION_ENUM(id, name, Piece) id,
  GRANRHEO_ALL_ADHESION_LAWS(GRANRHEO_ADHESION_ENUM)
#undef GRANRHEO_ADHESION_ENUM
};

#define GRANRHEO_ADHESION_CHECK(id, name, Piece) \
  static_assert(AdhesionPiece<Piece>, "adhesion row " name ": the piece does not satisfy AdhesionPiece");
GRANRHEO_ALL_ADHESION_LAWS(GRANRHEO_ADHESION_CHECK)
#undef GRANRHEO_ADHESION_CHECK

inline constexpr const char* AdhesionLawName(AdhesionLaw law) {
  switch (law) {
#define GRANRHEO_ADHESION_NAME(id, name, Piece) \
  case AdhesionLaw::id:                                  \
    return name;
    GRANRHEO_ALL_ADHESION_LAWS(GRANRHEO_ADHESION_NAME)
#undef GRANRHEO_ADHESION_NAME
  }
  return "?";
}

// The offered rows as (name, law) pairs, for the scene's choice parser.
inline constexpr std::pair<const char*, AdhesionLaw> kOfferedAdhesionLaws[] = {
#define GRANRHEO_ADHESION_OFFER(id, name, Piece) {name, AdhesionLaw::id},
    GRANRHEO_ADHESION_LAWS(GRANRHEO_ADHESION_OFFER)
#undef GRANRHEO_ADHESION_OFFER
};
inline constexpr bool AdhesionLawOffered(AdhesionLaw law) {
  for (const auto& [name, l] : kOfferedAdhesionLaws)
    if (l == law) return true;
  return false;
}

// Calls f(std::type_identity<Piece>{}) with the row's piece type: what a
// scene derives from a row without building it.
template <class F>
decltype(auto) VisitAdhesionType(AdhesionLaw law, F&& f) {
  switch (law) {
#define GRANRHEO_ADHESION_TYPE(id, name, Piece) \
  case AdhesionLaw::id:                         \
    return f(std::type_identity<Piece>{});
    GRANRHEO_ALL_ADHESION_LAWS(GRANRHEO_ADHESION_TYPE)
#undef GRANRHEO_ADHESION_TYPE
  }
  throw std::invalid_argument("VisitAdhesionType: unknown adhesion law");
}
// Whether it acts across a gap, w0 of a range, and the range of a chosen w0
// (contact/pieces.hpp, Work and RangeForWork).
inline bool AdhesionLawRanged(AdhesionLaw law) {
  return VisitAdhesionType(law, []<class P>(std::type_identity<P>) { return P::ranged; });
}
inline double AdhesionWork(AdhesionLaw law, double f0, double k, double range) {
  return VisitAdhesionType(law, [&]<class P>(std::type_identity<P>) { return P::Work(f0, k, range); });
}
inline double AdhesionRangeForWork(AdhesionLaw law, double f0, double k, double w0) {
  return VisitAdhesionType(law, [&]<class P>(std::type_identity<P>) { return P::RangeForWork(f0, k, w0); });
}

// Calls f once with the piece of `law` made from p, or with NoAdhesion when
// the law vanishes at p (unless `keep_vanishing`: tests run the adhesive
// kernel at f0 = 0). The one runtime switch, outside the force loop.
template <class F>
void VisitAdhesion(AdhesionLaw law, const AdhesionParameters& p, bool keep_vanishing, F&& f) {
  switch (law) {
#define GRANRHEO_ADHESION_VISIT(id, name, Piece) \
  case AdhesionLaw::id:                               \
    if (!keep_vanishing && Piece::Vanishes(p))        \
      f(NoAdhesion{});                                \
    else                                              \
      f(Piece::Make(p));                              \
    return;
    GRANRHEO_ALL_ADHESION_LAWS(GRANRHEO_ADHESION_VISIT)
#undef GRANRHEO_ADHESION_VISIT
  }
  throw std::invalid_argument("VisitAdhesion: unknown adhesion law");
}

}  // namespace granrheo::dem::contact
