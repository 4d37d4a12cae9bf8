# kiln — offline baking pipeline for real-time renderers.
# Layout and module boundaries: see docs/architecture.md.
cmake_minimum_required(VERSION 3.20)
project(kiln VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Offline lightmap and probe baker for real-time renderers")

if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(KILN_TOP_LEVEL ON)
else()
  set(KILN_TOP_LEVEL OFF)
endif()

option(KILN_BUILD_TESTS "Build kiln's tests" ${KILN_TOP_LEVEL})
option(KILN_INSTALL "Generate kiln's install rules" ${KILN_TOP_LEVEL})
option(KILN_BUILD_BENCH "Build the benchmark programs of bench/" ${KILN_TOP_LEVEL})
option(KILN_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(KILN_WERROR "Treat warnings in kiln's own code as errors (CI sets it)" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

list(APPEND CMAKE_MODULE_PATH "${PROJECT_SOURCE_DIR}/cmake")
include(GNUInstallDirs)
include(KilnDependencies)   # what the libraries need; shared with the installed KilnConfig.cmake
include(Kiln)               # kiln_add_bake(), also installed with the package
find_package(CLI11 CONFIG REQUIRED)   # the command line only

# Warnings apply to our targets only (kiln_target_defaults), never to the dependencies' headers.
function(kiln_target_defaults target)
  get_target_property(type ${target} TYPE)
  if(type STREQUAL "INTERFACE_LIBRARY")
    return()
  endif()
  # -fno-math-errno: kiln never reads errno after maths, and without it every sqrt carries a branch to
  # libm's errno path (it showed in the bake's sampling hot path). Results are unchanged.
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wshadow -fno-math-errno)
  # GCC 12 warns of overlapping memcpy inside std::string's operator+ where none can happen (GCC bug
  # 105329); with -Werror that false positive would fail the build of ordinary string concatenations.
  target_compile_options(${target} PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)
  if(KILN_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
  # The sanitizers' instrumentation makes GCC's -Wmaybe-uninitialized misfire inside library headers
  # (OpenMesh's property vectors); the plain build keeps the warning.
  if(KILN_SANITIZE)
    target_compile_options(${target} PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
  endif()
endfunction()

# kiln_add_module(<name> SOURCES ... [PUBLIC libs...] [PRIVATE libs...]): the static library kiln_<name>,
# alias and export name kiln::<name>, headers in ./include, installed with the KilnTargets export set.
function(kiln_add_module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  add_library(kiln_${name} STATIC ${ARG_SOURCES})
  add_library(kiln::${name} ALIAS kiln_${name})
  set_target_properties(kiln_${name} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME kiln_${name})
  target_include_directories(kiln_${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(kiln_${name} PUBLIC ${ARG_PUBLIC} PRIVATE ${ARG_PRIVATE})
  kiln_target_defaults(kiln_${name})
  if(KILN_INSTALL)
    install(TARGETS kiln_${name} EXPORT KilnTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
    install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  endif()
endfunction()

if(KILN_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

add_subdirectory(core)
add_subdirectory(scene)
add_subdirectory(atlas)
add_subdirectory(probes)
add_subdirectory(runtime)
add_subdirectory(bake)
add_subdirectory(encode)
add_subdirectory(output)
add_subdirectory(cli)
if(KILN_BUILD_BENCH)
  add_subdirectory(bench)
endif()

if(KILN_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(KILN_INSTALL)
  include(CMakePackageConfigHelpers)
  set(KILN_CMAKE_DIR "${CMAKE_INSTALL_LIBDIR}/cmake/Kiln")
  install(EXPORT KilnTargets NAMESPACE kiln:: DESTINATION "${KILN_CMAKE_DIR}")
  configure_package_config_file(cmake/KilnConfig.cmake.in
    "${PROJECT_BINARY_DIR}/KilnConfig.cmake" INSTALL_DESTINATION "${KILN_CMAKE_DIR}"
    PATH_VARS CMAKE_INSTALL_BINDIR)
  write_basic_package_version_file("${PROJECT_BINARY_DIR}/KilnConfigVersion.cmake"
    COMPATIBILITY SameMinorVersion)
  install(FILES "${PROJECT_BINARY_DIR}/KilnConfig.cmake" "${PROJECT_BINARY_DIR}/KilnConfigVersion.cmake"
                cmake/KilnDependencies.cmake cmake/Kiln.cmake
          DESTINATION "${KILN_CMAKE_DIR}")
endif()
