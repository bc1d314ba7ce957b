#pragma once
// The kernel for T = double: what the scalar simulator, the controllers and the models run.

#include <array>
#include <cstddef>
#include <utility>

#include "chaintune/kernel/number.h"

namespace chaintune::kernel {
#include "chaintune/kernel/loop-inl.h"
}  // namespace chaintune::kernel
