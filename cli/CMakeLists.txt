# The `kiln` command line: CLI11 is kept in main.cpp (it is slow to compile); one file per subcommand.
add_executable(kiln
  main.cpp
  atlas_command.cpp
  bake_command.cpp
  info_command.cpp
  probes_command.cpp
  tables.cpp
  view_command.cpp)
target_link_libraries(kiln PRIVATE kiln::scene kiln::atlas kiln::bake kiln::probes kiln::output kiln::runtime CLI11::CLI11
                                   nlohmann_json::nlohmann_json TBB::tbb)
target_compile_definitions(kiln PRIVATE KILN_VERSION="${PROJECT_VERSION}")
kiln_target_defaults(kiln)

if(KILN_INSTALL)
  install(TARGETS kiln EXPORT KilnTargets RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
