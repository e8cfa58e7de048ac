formation_add_test(NAME test_protocol
  SOURCES ../main.cpp test_ids.cpp test_codec.cpp test_rejects.cpp test_seq_tracker.cpp test_reference.cpp test_secoc.cpp
  LIBS formation_core
  LABELS protocol)
