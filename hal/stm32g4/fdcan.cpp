// The one instantiation of the FDCAN driver on the real registers (docs/hal.md).
#include "hal/stm32g4/fdcan.hpp"

namespace hal::stm32g4 {

template class FdCan<Mmio>;

}  // namespace hal::stm32g4
