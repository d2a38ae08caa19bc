# ---- tests of common/dds (owner: DDS developer) ----------------------------------------------
add_executable(test_dds unit/test_dds.cc)
target_link_libraries(test_dds PRIVATE
  stork_dds stork_test_support Catch2::Catch2WithMain stork_warnings)
catch_discover_tests(test_dds PROPERTIES TIMEOUT 60)

# Fast DDS's XML parser (tinyxml2) accepts some malformed files, e.g. "--" inside a comment;
# other tools that read the shipped profiles do not. A strict parser (expat) reads every one.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME "the shipped XML files (QoS profiles, DDS-Security governance and permissions) are well-formed"
    COMMAND ${Python3_EXECUTABLE} -c
      "import sys, xml.dom.minidom as m; [m.parse(f) for f in sys.argv[1:]]"
      ${PROJECT_SOURCE_DIR}/deploy/qos/stork_qos.xml
      ${PROJECT_SOURCE_DIR}/deploy/security/governance.xml
      ${PROJECT_SOURCE_DIR}/deploy/security/permissions.xml)
endif()
