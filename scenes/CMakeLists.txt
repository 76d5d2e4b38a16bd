# seatwin::scenes — placeholder until the module's sources land (its owner replaces this file).
add_library(seatwin_scenes INTERFACE)
add_library(seatwin::scenes ALIAS seatwin_scenes)
target_link_libraries(seatwin_scenes INTERFACE seatwin::sim)
