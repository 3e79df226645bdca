# Pure libraries: no Fast DDS, no Aravis (enforced by evfuse_check_layers()).
add_subdirectory(core)
add_subdirectory(config)
foreach(module io events vision calib detect fusion eval sim)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
