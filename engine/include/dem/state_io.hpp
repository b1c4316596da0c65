// Checkpoint state I/O: cereal's binary archives (libcereal-dev) with the engine's types.
//
// A stateful part of a simulation (the engine itself, a StepHook, a ForceContributor)
// writes and reads its state through one member template
//     template <class A> void state(A& ar) { ar(member1, member2, ...); }
// which save_state/load_state call with the output or the input archive, so that the list
// of what is saved is written once (docs/reliability.md: restart is exact).
// The archive is raw binary: a checkpoint is read back on the machine type that wrote it.
#pragma once
#include <cereal/archives/binary.hpp>
#include <cereal/types/string.hpp>
#include <cereal/types/utility.hpp>
#include <cereal/types/vector.hpp>

#include <type_traits>

#include "dem/simulation.hpp"
#include "dem/vec3.hpp"

namespace cereal {

/// Fixed-size Eigen matrices (Vec3, Mat3): their coefficients, raw.
template <class Archive, class S, int R, int C, int O, int MR, int MC>
requires(R > 0 && C > 0) void serialize(Archive& ar, Eigen::Matrix<S, R, C, O, MR, MC>& m) {
  ar(binary_data(m.data(), sizeof(S) * R * C));
}

}  // namespace cereal

namespace dem {

/// Saves or loads a part that another part owns (a servo inside the triaxial test).
template <class A>
void part_state(A& ar, Stateful& part) {
  if constexpr (std::is_same_v<A, cereal::BinaryOutputArchive>)
    part.save_state(ar);
  else
    part.load_state(ar);
}

}  // namespace dem

/// Defines Class::save_state and Class::load_state, both calling Class::state(ar).
#define DEM_STATE_FUNCTIONS(Class)                                            \
  void Class::save_state(cereal::BinaryOutputArchive& ar) const {             \
    const_cast<Class*>(this)->state(ar); /* state() only reads when saving */ \
  }                                                                           \
  void Class::load_state(cereal::BinaryInputArchive& ar) {                    \
    state(ar);                                                                \
  }
