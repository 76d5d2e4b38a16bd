# seatwin::slam — placeholder until the module's sources land (its owner replaces this file).
add_library(seatwin_slam INTERFACE)
add_library(seatwin::slam ALIAS seatwin_slam)
target_link_libraries(seatwin_slam INTERFACE seatwin::sim)
