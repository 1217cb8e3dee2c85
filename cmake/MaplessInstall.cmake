# Installation and Debian packages. `cmake --install` lays out the programs, the shipped data
# (profiles, experiments, policies, maps: the source tree's layout under share/mapless, so that
# the experiment files' relative paths still hold), the systemd unit and, unless the build is the
# agent alone, the core libraries with a CMake package config (find_package(mapless)).
# Components: "full" (everything: the mapless package) and "agent" (the agent, its profiles, unit
# and environment file: the mapless-agent package). deploy/package.sh runs CPack on them.
include(GNUInstallDirs)
set(MAPLESS_SHARE ${CMAKE_INSTALL_DATADIR}/mapless)
set(MAPLESS_UNIT_DIR lib/systemd/system)

# The robot's unit starts the installed agent: the repository's copy names /usr/local/bin, the
# installed one the prefix it is installed under (known at install time only).
set(_mapless_unit_code "
  file(READ \"${PROJECT_SOURCE_DIR}/deploy/robot/mapless-agent@.service\" unit)
  string(REPLACE \"/usr/local/bin/mapless-agent\" \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR}/mapless-agent\" unit \"\${unit}\")
  # One staging file per destination: installs into other prefixes may run side by side.
  string(MD5 where \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}\")
  file(WRITE \"${CMAKE_BINARY_DIR}/install/unit/\${where}/mapless-agent@.service\" \"\${unit}\")
  file(INSTALL DESTINATION \"\${CMAKE_INSTALL_PREFIX}/${MAPLESS_UNIT_DIR}\" TYPE FILE
       FILES \"${CMAKE_BINARY_DIR}/install/unit/\${where}/mapless-agent@.service\")")

# What both packages have: the agent, its profiles, its unit and environment file.
foreach(component agent full)
  install(TARGETS mapless-agent RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT ${component})
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/deploy/profiles DESTINATION ${MAPLESS_SHARE}/deploy COMPONENT ${component})
  install(CODE "${_mapless_unit_code}" COMPONENT ${component})
  install(FILES ${PROJECT_SOURCE_DIR}/deploy/robot/agent.env DESTINATION ${MAPLESS_SHARE}/deploy/robot COMPONENT ${component})
endforeach()

if(MAPLESS_AGENT_ONLY)
  set(MAPLESS_PACKAGE_COMPONENTS agent)
else()
  set(MAPLESS_PACKAGE_COMPONENTS agent full)
  install(TARGETS mapless mapless-sim mapless-trainer mapless-view RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT full)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/deploy/experiments ${PROJECT_SOURCE_DIR}/deploy/policies
          DESTINATION ${MAPLESS_SHARE}/deploy COMPONENT full
          PATTERN "*.csv" EXCLUDE PATTERN "events.out.tfevents.*" EXCLUDE)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/simulator/maps DESTINATION ${MAPLESS_SHARE}/simulator COMPONENT full
          PATTERN "tools" EXCLUDE)
  install(FILES ${PROJECT_SOURCE_DIR}/README.md ${PROJECT_SOURCE_DIR}/CONTRIBUTING.md DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT full)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR}/docs COMPONENT full)

  # The core libraries, their headers (and the generated Protobuf ones) and the package config.
  set(_mapless_core mapless_proto mapless_onnx_proto mapless_common mapless_simulator mapless_agent mapless_trainer)
  install(TARGETS ${_mapless_core} mapless_cli11 mapless_warnings EXPORT maplessTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT full)
  foreach(folder common simulator agent trainer)
    install(DIRECTORY ${PROJECT_SOURCE_DIR}/${folder}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT full)
  endforeach()
  install(DIRECTORY ${CMAKE_BINARY_DIR}/idl/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/mapless/proto COMPONENT full
          FILES_MATCHING PATTERN "*.pb.h" PATTERN "CMakeFiles" EXCLUDE)
  install(EXPORT maplessTargets NAMESPACE mapless:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mapless COMPONENT full)
  include(CMakePackageConfigHelpers)
  configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/maplessConfig.cmake.in
    ${CMAKE_BINARY_DIR}/install/maplessConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mapless)
  write_basic_package_version_file(${CMAKE_BINARY_DIR}/install/maplessConfigVersion.cmake COMPATIBILITY SameMinorVersion)
  install(FILES ${CMAKE_BINARY_DIR}/install/maplessConfig.cmake ${CMAKE_BINARY_DIR}/install/maplessConfigVersion.cmake
          DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mapless COMPONENT full)
endif()

# Debian packages (cpack -G DEB, from deploy/package.sh): one per component.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "aarch64|arm64")
  set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE arm64)
else()
  set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE amd64)
endif()
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME mapless)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_CONTACT "mapless developers <mapless@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Mapless multi-robot exploration with deep reinforcement learning over DDS")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
# Installs under DESTDIR with the real prefix, so that the unit names /usr/bin/mapless-agent.
set(CPACK_STRIP_FILES ON)
set(CPACK_SET_DESTDIR ON)
set(CPACK_INSTALL_PREFIX /usr)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL ${MAPLESS_PACKAGE_COMPONENTS})
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_FULL_PACKAGE_NAME mapless)
set(CPACK_DEBIAN_AGENT_PACKAGE_NAME mapless-agent)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(_mapless_agent_depends "libfastrtps2.9, libfastcdr1, libprotobuf32, libstdc++6, libc6")
set(CPACK_DEBIAN_AGENT_PACKAGE_DEPENDS "${_mapless_agent_depends}")
set(CPACK_DEBIAN_FULL_PACKAGE_DEPENDS "${_mapless_agent_depends}, libpng16-16, libyaml-cpp0.7, zlib1g")
# The Python module (python/) is in the full package: it is the core compiled in, for the same
# researchers; it needs Debian's Python and numpy, which a machine that only simulates can do without.
set(CPACK_DEBIAN_FULL_PACKAGE_RECOMMENDS "python3, python3-numpy")
# The full package has the agent's files too: it takes the agent package's place.
set(CPACK_DEBIAN_FULL_PACKAGE_CONFLICTS mapless-agent)
set(CPACK_DEBIAN_FULL_PACKAGE_REPLACES mapless-agent)
set(CPACK_DEBIAN_FULL_PACKAGE_PROVIDES mapless-agent)
set(CPACK_COMPONENT_FULL_DESCRIPTION "mapless: simulator, agent, trainer, the mapless tool, core libraries, profiles, policies, maps")
set(CPACK_COMPONENT_AGENT_DESCRIPTION "mapless-agent: one robot's agent process, its DDS profiles and systemd unit")
include(CPack)
