# seatwin::render — placeholder until the module's sources land (its owner replaces this file).
add_library(seatwin_render INTERFACE)
add_library(seatwin::render ALIAS seatwin_render)
target_link_libraries(seatwin_render INTERFACE seatwin::sim)
