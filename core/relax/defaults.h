// Defaults shared by more than one parameter struct of the relaxation (written once here).
#pragma once

namespace mw::relax {

// RelaxParams::polish_cap and AcceptanceParams::polish_cap: the quality polish's move cap, as a
// multiple of the springs' move cap (docs/relaxation.md, "Move cap, quality polish and
// acceptance guard").
inline constexpr double kDefaultPolishCap = 1.2;

}  // namespace mw::relax
