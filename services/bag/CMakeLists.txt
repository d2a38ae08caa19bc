# stork-bag: MCAP recording, replay, inspection, export and recovery (docs/bag.md).
find_package(zstd REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)

# stork_mcap: the pure MCAP library (no DDS): records, writer, reader, recovery.
add_library(stork_mcap STATIC
  crc32.cc
  mcap_types.cc
  mcap_compression.cc
  mcap_writer.cc
  mcap_reader.cc
  mcap_recover.cc)
target_include_directories(stork_mcap PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(stork_mcap PRIVATE zstd::libzstd_shared PkgConfig::LZ4 stork_warnings)

# The IDL texts of idl/*.idl, embedded at build time for the recorder's schema records.
set(bag_idl_names common sensor_data ground_truth joint_command robot_state swing_plan
    wbc_diagnostics disturbance disturbance_report)
set(bag_idl_files)
foreach(name IN LISTS bag_idl_names)
  list(APPEND bag_idl_files ${STORK_IDL_DIR}/${name}.idl)
endforeach()
set(bag_gen_dir ${CMAKE_CURRENT_BINARY_DIR}/generated)
add_custom_command(
  OUTPUT ${bag_gen_dir}/stork_idl_files.h
  COMMAND ${CMAKE_COMMAND} -DIDL_DIR=${STORK_IDL_DIR} "-DIDL_NAMES=${bag_idl_names}"
          -DOUT=${bag_gen_dir}/stork_idl_files.h -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_idl.cmake
  DEPENDS ${bag_idl_files} ${CMAKE_CURRENT_SOURCE_DIR}/embed_idl.cmake
  COMMENT "embedding idl/*.idl for stork-bag"
  VERBATIM)

# stork_bag_core: IDL/CDR decoding, drop-accounting metadata, info and export (no DDS).
add_library(stork_bag_core STATIC
  idl.cc
  idl_embedded.cc
  bag_metadata.cc
  bag_tools.cc
  ${bag_gen_dir}/stork_idl_files.h)
target_include_directories(stork_bag_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} PRIVATE ${bag_gen_dir})
target_link_libraries(stork_bag_core PUBLIC stork_mcap PRIVATE stork_warnings)

# stork-bag: the DDS shell (raw type, recorder, player) and the command line.
add_executable(stork-bag main.cc recorder.cc player.cc raw_type.cc)
target_link_libraries(stork-bag PRIVATE
  stork_bag_core stork_mcap stork_dds stork_log stork_rt fastrtps fastcdr CLI11::CLI11 Threads::Threads
  stork_warnings)
