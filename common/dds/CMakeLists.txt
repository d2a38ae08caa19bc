# ---- stork_dds (owner: DDS developer) ----------------------------------------------------------
# Participants, typed writers/readers from the XML QoS profiles in deploy/qos/stork_qos.xml,
# event counting, the staleness watchdog and the shared message <-> core-type conversions.
add_library(stork_dds STATIC
  qos.cc
  delivery_thread.cc
  events.cc
  participant.cc
  security.cc
  watchdog.cc
  conversions.cc)
target_include_directories(stork_dds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_compile_definitions(stork_dds PRIVATE
  STORK_DEFAULT_QOS_FILE="${STORK_SOURCE_DIR}/deploy/qos/stork_qos.xml"
  STORK_DEFAULT_SECURITY_DIR="${STORK_SOURCE_DIR}/deploy/security/generated")
target_link_libraries(stork_dds
  PUBLIC stork_msgs fastrtps fastcdr stork_log stork_types Threads::Threads
  PRIVATE stork_warnings)
