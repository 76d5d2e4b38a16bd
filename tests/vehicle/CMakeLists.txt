# tests for vehicle: physics against closed forms and invariants, thrusters, current, missions, contacts
seatwin_add_test(vehicle_dynamics_test
  SOURCES fossen_model_test.cpp thrusters_test.cpp current_test.cpp
  LIBS seatwin::vehicle LABELS unit)
seatwin_add_test(vehicle_mission_test
  SOURCES mission_test.cpp simulator_test.cpp collision_test.cpp
  LIBS seatwin::vehicle LABELS unit)
