# HAL unit tests: the fake bus through the CanPort interface, and the bxCAN driver
# against a register-block model (host only).
formation_add_test(NAME test_hal_fake SOURCES ../main.cpp test_fake_bus.cpp
  LIBS formation_hal_fake formation_firmware_flags)
if(TARGET formation_hal_linux)
  formation_add_test(NAME test_hal_linux SOURCES ../main.cpp test_linux_clock.cpp test_socketcan_errors.cpp
    LIBS formation_hal_linux)
endif()
formation_add_test(NAME test_hal_bxcan SOURCES ../main.cpp test_bxcan.cpp
  LIBS formation_hal_stm32f4)
formation_add_test(NAME test_hal_fdcan SOURCES ../main.cpp test_fdcan.cpp
  LIBS formation_hal_stm32g4)
# The conformance checks (hal/conformance) pass on the fake bus and the Linux tick and
# find seeded defects (docs/porting.md).
if(TARGET formation_hal_linux)
  formation_add_test(NAME test_hal_conformance SOURCES ../main.cpp test_conformance.cpp
    LIBS formation_hal_conformance formation_hal_fake formation_hal_linux)
endif()
