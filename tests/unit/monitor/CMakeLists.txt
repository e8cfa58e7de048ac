# formation-monitor's fleet view and candump reader (host_sim/monitor).
formation_add_test(NAME test_monitor SOURCES ../main.cpp test_fleet_view.cpp LIBS formation_monitor LABELS monitor)
