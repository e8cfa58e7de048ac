# Fixed-point core: fixed.hpp properties, and fixed_math accuracy against long double.
formation_add_test(NAME test_fixed
  SOURCES ../main.cpp test_fixed_basic.cpp test_fixed_props.cpp test_fixed_sqrt.cpp test_fixed_div.cpp test_fixed_trig.cpp
  LIBS formation_core)
# Dense sweeps of the rsqrt kernel and sincos (FORMATION_SWEEP_STRIDE=1: exhaustive).
formation_add_test(NAME test_fixed_sweep SOURCES ../main.cpp test_fixed_sweep.cpp LIBS formation_core LABELS slow)
