#include "dem/io/engine_state.hpp"

#include <H5Cpp.h>

#include "dem/h5util.hpp"

namespace granrheo::dem::io {

void WriteEngineState(H5::Group& g, const EngineState& st) {
  using namespace h5;
  const ParticleArrays& p = st.particles;
  WriteVector(g, "x", p.x);
  WriteVector(g, "y", p.y);
  WriteVector(g, "vx", p.vx);
  WriteVector(g, "vy", p.vy);
  WriteVector(g, "omega", p.omega);
  WriteVector(g, "radius", p.radius);
  WriteVector(g, "fx", p.fx);
  WriteVector(g, "fy", p.fy);
  WriteVector(g, "torque", p.torque);
  WriteVector(g, "id", p.id);
  if (!p.afx.empty()) {
    WriteVector(g, "afx", p.afx);
    WriteVector(g, "afy", p.afy);
  }
  WriteVector(g, "pair_i", st.pairs.i);
  WriteVector(g, "pair_j", st.pairs.j);
  WriteVector(g, "pair_sy", st.pairs.sy);
  WriteVector(g, "pair_history", st.pairs.history);
  if (!st.pairs.bond.empty()) WriteVector(g, "pair_bond", st.pairs.bond);
  WriteVector(g, "pair_xshift", st.pairs.xshift);
  WriteVector(g, "x0", st.x0);
  WriteVector(g, "y0", st.y0);
  WriteScalar(g, "L", st.box.L);
  WriteScalar(g, "h", st.box.h);
  WriteScalar(g, "offset", st.box.offset);
  WriteScalar(g, "shear_rate", st.box.shear_rate);
  WriteScalar(g, "h0", st.h0);
  WriteScalar(g, "offset_since", st.offset_since);
  WriteScalar(g, "strain", st.strain);
  WriteScalar(g, "time", st.time);
  WriteScalar(g, "steps", st.steps);
  WriteScalar(g, "rebuilds", st.rebuilds);
  WriteScalar(g, "lost_histories", st.lost_histories);
  WriteScalar(g, "syy_contact", st.syy_contact);
  WriteScalar(g, "syy_kinetic", st.syy_kinetic);
  WriteScalar(g, "max_overlap", st.max_overlap);
  WriteScalar(g, "barostat", static_cast<std::int64_t>(st.barostat));
  WriteScalar(g, "fixed_height_rate", st.fixed_height_rate);
}

EngineState ReadEngineState(const H5::Group& g) {
  using namespace h5;
  EngineState st;
  ParticleArrays& p = st.particles;
  p.x = ReadVector<double>(g, "x");
  p.y = ReadVector<double>(g, "y");
  p.vx = ReadVector<double>(g, "vx");
  p.vy = ReadVector<double>(g, "vy");
  p.omega = ReadVector<double>(g, "omega");
  p.radius = ReadVector<double>(g, "radius");
  p.fx = ReadVector<double>(g, "fx");
  p.fy = ReadVector<double>(g, "fy");
  p.torque = ReadVector<double>(g, "torque");
  p.id = ReadVector<std::int32_t>(g, "id");
  if (g.nameExists("afx") && g.nameExists("afy")) {
    p.afx = ReadVector<double>(g, "afx");
    p.afy = ReadVector<double>(g, "afy");
  }
  st.pairs.i = ReadVector<std::int32_t>(g, "pair_i");
  st.pairs.j = ReadVector<std::int32_t>(g, "pair_j");
  st.pairs.sy = ReadVector<std::int8_t>(g, "pair_sy");
  st.pairs.history = ReadVector<double>(g, "pair_history");
  if (g.nameExists("pair_bond")) st.pairs.bond = ReadVector<double>(g, "pair_bond");
  st.pairs.xshift = ReadVector<double>(g, "pair_xshift");
  st.x0 = ReadVector<double>(g, "x0");
  st.y0 = ReadVector<double>(g, "y0");
  st.box.L = ReadScalar<double>(g, "L");
  st.box.h = ReadScalar<double>(g, "h");
  st.box.offset = ReadScalar<double>(g, "offset");
  st.box.shear_rate = ReadScalar<double>(g, "shear_rate");
  st.h0 = ReadScalar<double>(g, "h0");
  st.offset_since = ReadScalar<double>(g, "offset_since");
  st.strain = ReadScalar<double>(g, "strain");
  st.time = ReadScalar<double>(g, "time");
  st.steps = ReadScalar<std::int64_t>(g, "steps");
  st.rebuilds = ReadScalar<std::int64_t>(g, "rebuilds");
  st.lost_histories = ReadScalar<std::int64_t>(g, "lost_histories");
  st.syy_contact = ReadScalar<double>(g, "syy_contact");
  st.syy_kinetic = ReadScalar<double>(g, "syy_kinetic");
  st.max_overlap = ReadScalar<double>(g, "max_overlap");
  st.barostat = ReadScalar<std::int64_t>(g, "barostat") != 0;
  st.fixed_height_rate = ReadScalar<double>(g, "fixed_height_rate");
  return st;
}

}  // namespace granrheo::dem::io
