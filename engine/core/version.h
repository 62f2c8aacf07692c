#pragma once

namespace pm {
// PANELMARK_VERSION comes from project(VERSION) in the top-level CMakeLists.txt.
inline constexpr const char* kVersion = PANELMARK_VERSION;
}  // namespace pm
