# Batch runner, world core and the reproduced qualitative claims (docs/reproduction.md).
formation_add_test(NAME test_batch SOURCES ../main.cpp test_batch.cpp LIBS formation_batch)
target_compile_definitions(test_batch PRIVATE FORMATION_EXPERIMENTS_DIR="${CMAKE_SOURCE_DIR}/host_sim/experiments")
