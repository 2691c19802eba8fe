cmake_minimum_required(VERSION 3.20)
project(Penumbra VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# Shared edges must evaluate bit-identically from both sides: no contraction into FMAs.
add_compile_options(-Wall -Wextra -ffp-contract=off)

# x86-64-v2 by default (SSE4.1 and 4.2: every x86-64 CPU since about 2009), for floor and ceil
# in one instruction. Images do not change: no FMA (that is v3), and contraction is off.
set(PENUMBRA_ARCH "x86-64-v2" CACHE STRING "-march= for x86-64 builds ('' for the compiler's default)")
if(PENUMBRA_ARCH AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  include(CheckCXXCompilerFlag)
  string(MAKE_C_IDENTIFIER "PENUMBRA_HAS_${PENUMBRA_ARCH}" has_arch)
  check_cxx_compiler_flag(-march=${PENUMBRA_ARCH} ${has_arch})
  if(${has_arch})
    add_compile_options(-march=${PENUMBRA_ARCH})
  else()
    message(WARNING "the compiler does not take -march=${PENUMBRA_ARCH}: the default is used")
  endif()
endif()

# -DPENUMBRA_SANITIZE=address,undefined builds everything with those sanitizers; any report fails.
set(PENUMBRA_SANITIZE "" CACHE STRING "Sanitizers to build with (e.g. address,undefined)")
if(PENUMBRA_SANITIZE)
  add_compile_options(-fsanitize=${PENUMBRA_SANITIZE} -fno-sanitize-recover=all
    -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${PENUMBRA_SANITIZE})
endif()

# -DPENUMBRA_FUZZ=ON (with clang): coverage for libFuzzer everywhere, and the penumbra_fuzz
# (tests/fuzz/rib_fuzzer.cpp) and penumbra_shader_fuzz (tests/fuzz/shader_fuzzer.cpp) targets.
# tools/fuzz configures, builds and runs them.
option(PENUMBRA_FUZZ "Build the libFuzzer target (clang)" OFF)
if(PENUMBRA_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

include(GNUInstallDirs)
find_package(PkgConfig REQUIRED)
# OpenImageIO's CMake config names /usr/include/opencv4 on Debian 12: use pkg-config. Only the
# image library plugin (and the tests) link it.
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
find_package(OpenEXR 3 REQUIRED CONFIG)
find_package(PNG REQUIRED)
find_package(TIFF REQUIRED)
find_package(TBB REQUIRED)
find_package(ZLIB REQUIRED)
find_package(glm REQUIRED)
find_package(embree 3 REQUIRED)
# xsimd (header-only: the hider's batched sample test); its CMake config names an xtl library
# Debian does not ship.
find_path(XSIMD_INCLUDE_DIR xsimd/xsimd.hpp REQUIRED)
# OpenSubdiv's CMake config names static libraries Debian does not ship.
find_library(OSD_CPU_LIBRARY osdCPU REQUIRED)
find_path(OSD_INCLUDE_DIR opensubdiv/bfr/surfaceFactory.h REQUIRED)
# libmcpp: the C preprocessor the shading-language compiler runs (Debian libmcpp-dev).
find_library(MCPP_LIBRARY NAMES mcpp REQUIRED)
find_path(MCPP_INCLUDE_DIR mcpp_lib.h REQUIRED)

# Penumbra::hider: the stochastic hider and the sample generators, scene-free, on GLM alone
# (for people unit-testing a hiding stage; see examples/hider_unit_test).
add_library(penumbra_hider STATIC renderer/hider/hider.cpp renderer/hider/lensbins.cpp
  renderer/sampling/samples.cpp
  renderer/sampling/sobol.cpp renderer/sampling/adaptive.cpp)
target_include_directories(penumbra_hider PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
  # <penumbra/renderer/hider/hider.h> for users; the headers name each other from include/penumbra.
  $<INSTALL_INTERFACE:include> $<INSTALL_INTERFACE:include/penumbra>)
target_compile_definitions(penumbra_hider PUBLIC GLM_FORCE_XYZW_ONLY)
target_link_libraries(penumbra_hider PUBLIC glm::glm)
target_include_directories(penumbra_hider PRIVATE ${XSIMD_INCLUDE_DIR})
set_target_properties(penumbra_hider PROPERTIES EXPORT_NAME hider POSITION_INDEPENDENT_CODE ON)
add_library(Penumbra::hider ALIAS penumbra_hider)
if(PENUMBRA_SANITIZE)  # what links a sanitized library needs the sanitizers' runtimes too
  target_link_options(penumbra_hider PUBLIC -fsanitize=${PENUMBRA_SANITIZE})
endif()

# Penumbra::renderer: RIB, scene, dicing, shading, film, both visibility methods.
file(GLOB PENUMBRA_SOURCES CONFIGURE_DEPENDS
  renderer/util/*.cpp renderer/rib/*.cpp renderer/scene/*.cpp renderer/geometry/*.cpp
  renderer/dicing/*.cpp renderer/compare/*.cpp renderer/film/*.cpp renderer/shade/*.cpp
  renderer/reyes/*.cpp renderer/raytrace/*.cpp renderer/render/*.cpp renderer/accuracy/*.cpp
  renderer/image/*.cpp shading/*.cpp shading/rsl/*.cpp)
add_library(penumbra_core STATIC ${PENUMBRA_SOURCES})
target_include_directories(penumbra_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}> $<INSTALL_INTERFACE:include/penumbra>
  ${OSD_INCLUDE_DIR})
target_compile_definitions(penumbra_core PUBLIC PENUMBRA_VERSION="${PROJECT_VERSION}")
target_link_libraries(penumbra_core PUBLIC penumbra_hider TBB::tbb ZLIB::ZLIB glm::glm embree
  ${OSD_CPU_LIBRARY} OpenEXR::OpenEXR PNG::PNG TIFF::TIFF ${CMAKE_DL_LIBS} ${MCPP_LIBRARY})
target_include_directories(penumbra_core PRIVATE ${MCPP_INCLUDE_DIR})
# Penumbra's own shaders (shaders/*.sl): the default shader search path ("@").
target_compile_definitions(penumbra_core PRIVATE
  PENUMBRA_SHADERS_SOURCE="${CMAKE_CURRENT_SOURCE_DIR}/shaders"
  PENUMBRA_SHADERS_INSTALLED="${CMAKE_INSTALL_FULL_DATADIR}/penumbra/shaders")
set_target_properties(penumbra_core PROPERTIES EXPORT_NAME renderer)
add_library(Penumbra::renderer ALIAS penumbra_core)

# The image library plugin: OpenImageIO behind renderer/image/imagelibrary.h, loaded on first
# use (beside the program, or installed in lib/penumbra), so that a frame that needs no texture
# and writes OpenEXR, PNG or TIFF starts without OIIO's 260 shared libraries.
add_library(penumbra_oiio MODULE renderer/image/plugin/oiio.cpp)
target_include_directories(penumbra_oiio PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(penumbra_oiio PRIVATE PkgConfig::OIIO)
set_target_properties(penumbra_oiio PROPERTIES PREFIX "" CXX_VISIBILITY_PRESET hidden)
target_compile_definitions(penumbra_core PRIVATE
  PENUMBRA_IMAGE_PLUGIN_FILE="penumbra_oiio.so"
  PENUMBRA_IMAGE_PLUGIN_INSTALLED="${CMAKE_INSTALL_FULL_LIBDIR}/penumbra/penumbra_oiio.so"
  PENUMBRA_IMAGE_PLUGIN_BUILT="$<TARGET_FILE:penumbra_oiio>")
add_dependencies(penumbra_core penumbra_oiio)

# The RI state machine: RIB requests in, typed frame descriptions (Scene) out. Its own target,
# so the renderer cannot reach back into it.
file(GLOB PENUMBRA_RI_SOURCES CONFIGURE_DEPENDS renderer/ri/*.cpp)
add_library(penumbra_ri STATIC ${PENUMBRA_RI_SOURCES})
target_link_libraries(penumbra_ri PUBLIC penumbra_core)
set_target_properties(penumbra_ri PROPERTIES EXPORT_NAME ri)
add_library(Penumbra::ri ALIAS penumbra_ri)

# The git commit for --version and image metadata, refreshed at every build.
add_custom_target(penumbra_gitversion
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_CURRENT_SOURCE_DIR}
    -DOUT=${CMAKE_CURRENT_BINARY_DIR}/generated/gitversion.h -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/gitversion.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/generated/gitversion.h)

add_executable(penumbra renderer/cli/main.cpp renderer/cli/compare.cpp renderer/cli/accuracy.cpp
  renderer/cli/shadercmd.cpp)
target_link_libraries(penumbra PRIVATE penumbra_ri)
# penumbra accuracy --plot runs tools/accuracy_plot.py: from the tree, or installed beside it.
target_compile_definitions(penumbra PRIVATE PENUMBRA_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
target_include_directories(penumbra PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
add_dependencies(penumbra penumbra_gitversion)

# cmake --install: the command, both libraries, their headers and a CMake package
# (find_package(Penumbra CONFIG) gives Penumbra::hider and Penumbra::renderer).
include(CMakePackageConfigHelpers)
install(TARGETS penumbra RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS penumbra_oiio LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/penumbra)
install(FILES tools/accuracy_plot.py DESTINATION ${CMAKE_INSTALL_DATADIR}/penumbra)
install(DIRECTORY shaders/ DESTINATION ${CMAKE_INSTALL_DATADIR}/penumbra/shaders
  FILES_MATCHING PATTERN "*.sl" PATTERN "*.h")
install(TARGETS penumbra_hider penumbra_core penumbra_ri EXPORT PenumbraTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY renderer shading DESTINATION include/penumbra FILES_MATCHING PATTERN "*.h")
install(EXPORT PenumbraTargets NAMESPACE Penumbra::
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/Penumbra)
configure_package_config_file(cmake/PenumbraConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/PenumbraConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/Penumbra)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/PenumbraConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/PenumbraConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/PenumbraConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/Penumbra)

include(CTest)
if(BUILD_TESTING)
  find_package(Catch2 REQUIRED)
  file(GLOB TEST_SOURCES CONFIGURE_DEPENDS tests/*_test.cpp)
  add_executable(penumbra_tests tests/main.cpp ${TEST_SOURCES})
  target_link_libraries(penumbra_tests PRIVATE penumbra_ri PkgConfig::OIIO Catch2::Catch2)
  target_include_directories(penumbra_tests PRIVATE ${XSIMD_INCLUDE_DIR})
  target_compile_definitions(penumbra_tests PRIVATE
    PENUMBRA_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
    PENUMBRA_BINARY="$<TARGET_FILE:penumbra>")
  include(Catch)
  catch_discover_tests(penumbra_tests WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  add_dependencies(penumbra_tests penumbra)
  # The installed package from a standalone project: install to a scratch prefix, then build
  # and run examples/hider_unit_test against it.
  add_test(NAME "cli:the installed hider package builds and passes the standalone example"
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_install.sh ${CMAKE_CURRENT_BINARY_DIR}
      ${CMAKE_CURRENT_SOURCE_DIR}/examples/hider_unit_test)
  set_tests_properties("cli:the installed hider package builds and passes the standalone example"
    PROPERTIES TIMEOUT 300)
  # tools/bench end to end (two builds, a history line, the docs table), without callgrind.
  add_test(NAME "cli:tools/bench measures a scene, appends its history and writes the table"
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_bench.sh $<TARGET_FILE:penumbra>)
  # A test case whose name catch_discover_tests splits would pass without running: fail instead.
  add_test(NAME "cli:every ctest entry runs a test case"
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tools/check_ctest_entries.sh
      $<TARGET_FILE:penumbra_tests> ${CMAKE_CURRENT_BINARY_DIR})
endif()

# Every RIB of the shared corpus renders and writes its displays (when the corpus is there).
set(PENUMBRA_CORPUS "${CMAKE_CURRENT_SOURCE_DIR}/../shared/rib-corpus/aqsis" CACHE PATH
    "The RIB corpus to render in the tests")
if(BUILD_TESTING AND EXISTS "${PENUMBRA_CORPUS}")
  file(GLOB_RECURSE CORPUS_RIBS RELATIVE "${PENUMBRA_CORPUS}" "${PENUMBRA_CORPUS}/*.rib")
  foreach(rib ${CORPUS_RIBS})
    get_filename_component(name "${rib}" NAME)
    if(name STREQUAL "world.rib" OR name STREQUAL "lights.rib")
      continue()  # archives read by the scenes beside them
    endif()
    add_test(NAME "corpus:${rib}"
      COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tools/render_corpus_file.sh
        $<TARGET_FILE:penumbra> ${PENUMBRA_CORPUS} ${rib})
    set_tests_properties("corpus:${rib}" PROPERTIES TIMEOUT 120)
  endforeach()
elseif(BUILD_TESTING)
  # Without the corpus the corpus tests say they are skipped instead of vanishing.
  add_test(NAME "corpus:skipped (no corpus at ${PENUMBRA_CORPUS})"
    COMMAND bash -c "echo 'the RIB corpus is not at ${PENUMBRA_CORPUS}: skipped'; exit 77")
  set_tests_properties("corpus:skipped (no corpus at ${PENUMBRA_CORPUS})" PROPERTIES
    SKIP_RETURN_CODE 77)
endif()

# Hostile inputs that once broke Penumbra (tests/fuzz: the fuzz findings and what libFuzzer
# found since): each ends as its .expect file says, within seconds, without a sanitizer report.
if(BUILD_TESTING)
  file(GLOB FUZZ_EXPECTS "${CMAKE_CURRENT_SOURCE_DIR}/tests/fuzz/*.expect")
  foreach(expect ${FUZZ_EXPECTS})
    get_filename_component(name "${expect}" NAME_WE)
    add_test(NAME "cli:fuzz input ${name}"
      COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tools/run_fuzz_input.sh
        $<TARGET_FILE:penumbra> ${CMAKE_CURRENT_SOURCE_DIR}/tests/fuzz ${name})
    set_tests_properties("cli:fuzz input ${name}" PROPERTIES TIMEOUT 90 LABELS fuzz)
  endforeach()
endif()

# tools/farm on a real one-node Slurm cluster (tools/slurm-local); one cluster at a time.
if(BUILD_TESTING)
  foreach(case
      "identical|a 6-frame shot through tools/farm submit --wait equals a local render"
      "resubmit|a task killed mid-frame leaves no partial image and submitting again completes the shot"
      "failure|a failing frame is tried twice then reported with its FILE:LINE error"
      "noslurm|without a reachable Slurm tools/farm says so and exits 1")
    string(REPLACE "|" ";" parts "${case}")
    list(GET parts 0 mode)
    list(GET parts 1 title)
    add_test(NAME "cli:farm: ${title}"
      COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_farm.sh $<TARGET_FILE:penumbra>
        ${CMAKE_CURRENT_SOURCE_DIR} ${mode})
    set_tests_properties("cli:farm: ${title}" PROPERTIES TIMEOUT 300 LABELS farm
      RESOURCE_LOCK slurm SKIP_RETURN_CODE 77)
  endforeach()
endif()

# The paper's figures render (small) through the command, with the passes they ask for.
if(BUILD_TESTING)
  file(GLOB PAPER_RIBS "${CMAKE_CURRENT_SOURCE_DIR}/scenes/paper/*.rib")
  foreach(rib ${PAPER_RIBS})
    get_filename_component(name "${rib}" NAME_WE)
    add_test(NAME "paper:${name}"
      COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tools/render_paper_scene.sh
        $<TARGET_FILE:penumbra> ${CMAKE_CURRENT_SOURCE_DIR}/scenes/paper ${name})
    set_tests_properties("paper:${name}" PROPERTIES TIMEOUT 120)
  endforeach()
endif()

if(PENUMBRA_FUZZ)
  add_executable(penumbra_fuzz tests/fuzz/rib_fuzzer.cpp)
  target_link_libraries(penumbra_fuzz PRIVATE penumbra_ri)
  target_link_options(penumbra_fuzz PRIVATE -fsanitize=fuzzer)
  # Shading-language sources: preprocessor, parser, compiler and a run over a small grid.
  add_executable(penumbra_shader_fuzz tests/fuzz/shader_fuzzer.cpp)
  target_link_libraries(penumbra_shader_fuzz PRIVATE penumbra_ri)
  target_link_options(penumbra_shader_fuzz PRIVATE -fsanitize=fuzzer)
endif()

# tools/convergence: the samplers' error against N on motion and defocus (docs/pipeline.md table).
add_executable(penumbra_convergence tools/convergence.cpp)
target_link_libraries(penumbra_convergence PRIVATE penumbra_core)
