# @brief Generates C++ types from the IDL files at build time (never committed, never edited).
find_program(FASTDDSGEN fastddsgen REQUIRED)

set(EVFUSE_IDL Header Image EventPacket Triggers Detections FusedObjects Extrinsic Health)
set(gen_root ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(gen_dir ${gen_root}/evfuse/msg)
file(MAKE_DIRECTORY ${gen_dir})

# fastddsgen also parses the included Header.idl on every run, and parallel runs race: under load
# one of them reads it as empty ("Header.idl:1:0: error: mismatched input '<EOF>'"). Ninja runs
# the generator one file at a time (job pool of size 1); other build steps stay parallel.
set_property(GLOBAL APPEND PROPERTY JOB_POOLS evfuse_fastddsgen=1)
set(gen_sources "")
foreach(name IN LISTS EVFUSE_IDL)
  set(idl ${CMAKE_CURRENT_SOURCE_DIR}/${name}.idl)
  set(outs ${gen_dir}/${name}.h ${gen_dir}/${name}.cxx ${gen_dir}/${name}PubSubTypes.h
           ${gen_dir}/${name}PubSubTypes.cxx)
  add_custom_command(
    OUTPUT ${outs}
    COMMAND ${CMAKE_COMMAND} -DFASTDDSGEN=${FASTDDSGEN} -DIDL=${idl} -DOUT_DIR=${gen_dir}
            -DIDL_DIR=${CMAKE_CURRENT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/run_fastddsgen.cmake
    DEPENDS ${idl} ${CMAKE_CURRENT_SOURCE_DIR}/Header.idl
            ${CMAKE_CURRENT_SOURCE_DIR}/run_fastddsgen.cmake
    COMMENT "fastddsgen ${name}.idl"
    JOB_POOL evfuse_fastddsgen
    VERBATIM)
  list(APPEND gen_sources ${gen_dir}/${name}.cxx ${gen_dir}/${name}PubSubTypes.cxx)
endforeach()

add_library(evfuse_msgs STATIC ${gen_sources})
add_library(evfuse::msgs ALIAS evfuse_msgs)
target_include_directories(evfuse_msgs SYSTEM PUBLIC ${gen_root})
target_link_libraries(evfuse_msgs PUBLIC fastcdr fastrtps)

# The IDL text of every type (Header.idl inlined), the schemas of MCAP recordings (evfuse_wire).
set(idl_text_source ${gen_root}/evfuse/idl_text.cpp)
set(idl_files "")
foreach(name IN LISTS EVFUSE_IDL)
  list(APPEND idl_files ${CMAKE_CURRENT_SOURCE_DIR}/${name}.idl)
endforeach()
list(REMOVE_ITEM EVFUSE_IDL Header)
list(JOIN EVFUSE_IDL "," idl_names)
add_custom_command(
  OUTPUT ${idl_text_source}
  COMMAND ${CMAKE_COMMAND} -DIDL_DIR=${CMAKE_CURRENT_SOURCE_DIR} -DNAMES=${idl_names}
          -DOUT=${idl_text_source} -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_idl.cmake
  DEPENDS ${idl_files} ${CMAKE_CURRENT_SOURCE_DIR}/embed_idl.cmake
  COMMENT "Embedding the IDL texts"
  VERBATIM)
add_library(evfuse_idl_text STATIC ${idl_text_source})
