# seatwin_set_target_defaults(tgt): warnings, include root, language level for every seatwin target.
function(seatwin_set_target_defaults tgt)
  target_compile_features(${tgt} PUBLIC cxx_std_20)
  target_include_directories(${tgt} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
  target_compile_options(${tgt} PRIVATE -Wall -Wextra)
  if(SEATWIN_WERROR)
    target_compile_options(${tgt} PRIVATE -Werror)
  endif()
endfunction()

# seatwin_add_module(name SOURCES ... PUBLIC_LIBS ... PRIVATE_LIBS ...): one library per module folder,
# target seatwin_<name>, alias seatwin::<name>.
function(seatwin_add_module name)
  cmake_parse_arguments(M "" "" "SOURCES;PUBLIC_LIBS;PRIVATE_LIBS" ${ARGN})
  add_library(seatwin_${name} STATIC ${M_SOURCES})
  add_library(seatwin::${name} ALIAS seatwin_${name})
  seatwin_set_target_defaults(seatwin_${name})
  target_link_libraries(seatwin_${name} PUBLIC ${M_PUBLIC_LIBS} PRIVATE ${M_PRIVATE_LIBS})
endfunction()
