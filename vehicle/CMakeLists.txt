# seatwin::vehicle — placeholder until the module's sources land (its owner replaces this file).
add_library(seatwin_vehicle INTERFACE)
add_library(seatwin::vehicle ALIAS seatwin_vehicle)
target_link_libraries(seatwin_vehicle INTERFACE seatwin::sim)
