#pragma once
// Default seeds: one place for the seed a seeded generator uses when the user gives none
// (--seed), so that runs are reproducible and the defaults agree across commands and
// libraries. Tests take theirs from tests/support/test_seed.h (CTR_TEST_SEED overrides).

#include <cstdint>

namespace ctr::core {

/// The default seed of the user-overridable generators: `ctrguide device-sim` / `haptics --sim`
/// (--seed), `scene check` (the acceptance sample), `ik`'s cold-start search
/// (ik::ColdStartOptions), roadmap feasibility (roadmap::FeasibilityOptions). (The simulated
/// device's own default, haptics::SimOptions::seed, is the same 1.)
inline constexpr std::uint32_t kDefaultSeed = 1;

}  // namespace ctr::core
