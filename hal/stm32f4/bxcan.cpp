// The one instantiation of the bxCAN driver for the real controller (memory-mapped).
// Host tests instantiate BxCan with a register model instead.
#include "hal/stm32f4/bxcan.hpp"

namespace hal::stm32f4 {

template class BxCan<Mmio>;

}  // namespace hal::stm32f4
