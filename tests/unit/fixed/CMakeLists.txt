formation_add_test(NAME test_fixed SOURCES ../main.cpp test_fixed_basic.cpp LIBS formation_core)
