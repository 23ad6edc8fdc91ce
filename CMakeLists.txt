cmake_minimum_required(VERSION 3.25)
project(chute_flow VERSION 0.1.0 LANGUAGES C CXX)  # C: CMake's HDF5 probe compiles C

# Release with optimisation unless the caller asks for something else.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(CHUTE_WARNINGS_AS_ERRORS "Treat compiler warnings as errors (CI turns this on)" OFF)
option(CHUTE_NATIVE "Optimise for the build machine's CPU (-march=native)" OFF)

add_library(chute_warnings INTERFACE)
target_compile_options(chute_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
  -Wno-sign-conversion)
if(CHUTE_WARNINGS_AS_ERRORS)
  target_compile_options(chute_warnings INTERFACE -Werror)
endif()
# Bit-for-bit reproducibility: no contraction of a*b+c into FMA, which the
# compiler would otherwise do differently in differently inlined copies.
add_compile_options(-ffp-contract=off)
# sqrt of a negative number is a bug caught elsewhere; errno is never read.
add_compile_options(-fno-math-errno)
if(CHUTE_NATIVE)
  add_compile_options(-march=native)
endif()

# Sanitizer builds (CMakePresets.json: sanitize-address, sanitize-thread;
# tests/sanitize.sh runs the suites under them, RELIABILITY.md the results).
# Every report fails: UBSan does not recover. The contact kernels are built
# as one clone (engine/chute/kernel_clones.hpp says why).
set(CHUTE_SANITIZE "" CACHE STRING "Sanitizers to build with: address,undefined or thread (empty: none)")
if(CHUTE_SANITIZE)
  if(NOT CHUTE_SANITIZE MATCHES "^(address,undefined|address|undefined|thread)$")
    message(FATAL_ERROR "CHUTE_SANITIZE: expected address,undefined, address, undefined or thread, "
                        "got '${CHUTE_SANITIZE}'")
  endif()
  add_compile_options(-fsanitize=${CHUTE_SANITIZE} -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=${CHUTE_SANITIZE})
  if(CHUTE_SANITIZE MATCHES "undefined")
    add_compile_options(-fno-sanitize-recover=undefined)
  endif()
  add_compile_definitions(CHUTE_SANITIZE)
endif()
# The libFuzzer harnesses (tests/fuzz, clang only; tests/fuzz.sh runs them):
# every library instrumented for the fuzzer's coverage guidance and for
# llvm-cov's source coverage, the harnesses linked with libFuzzer's main.
# A build of its own (the preset fuzz): the guidance's comparison hooks make
# the engine's loops some 30 times slower, too slow for the test suites.
option(CHUTE_FUZZ "Build the libFuzzer harnesses of the readers of outside input (clang)" OFF)
if(CHUTE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "CHUTE_FUZZ needs clang (libFuzzer), not ${CMAKE_CXX_COMPILER_ID}")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link -fprofile-instr-generate -fcoverage-mapping)
  add_link_options(-fprofile-instr-generate)
endif()

# Installed programs keep the run paths of their libraries outside the
# system's (Debian's serial HDF5 lives in a directory of its own).
set(CMAKE_INSTALL_RPATH_USE_LINK_PATH ON)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenMP)
# One run shared among MPI ranks (engine/chute_mpi): its C API, from
# Debian's Open MPI (deploy/install-deps.sh installs it).
option(CHUTE_MPI "Build the runs shared among MPI ranks (needs MPI)" ON)
if(CHUTE_MPI)
  find_package(MPI REQUIRED COMPONENTS C)
endif()

add_subdirectory(engine)
add_subdirectory(io)
add_subdirectory(proto)
add_subdirectory(scenefile)
add_subdirectory(eventlog)
add_subdirectory(server)
add_subdirectory(client)
add_subdirectory(apps)
add_subdirectory(bench)
add_subdirectory(python/chute/web/page)  # the dashboard's page: npm ci + esbuild (skipped without node/npm)

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()

# Installation (cmake --install build) and the Debian packages (cpack), one
# per kind of user (deploy/README.md):
# - component `service`, the package chute-flow: bin/ the three programs;
#   share/chute/examples the examples, protocols, scenes and campaigns
#   (those written in Python go with the python component);
#   /etc/chute/chuted.conf and the systemd unit. No Python.
# - component `python`, the package python3-chute-flow: the Python package
#   (chute.client and chute.analysis) with its compiled schema, where
#   Debian's python3 finds it (lib/python3/dist-packages), with Debian's
#   numpy, scipy, matplotlib, h5py, zmq and protobuf.
# The same package as a wheel: python/pyproject.toml, deploy/build-wheel.sh.
include(GNUInstallDirs)
set(CHUTE_PYTHON_INSTALL_DIR lib/python3/dist-packages)
install(TARGETS chuted chutectl chute-run RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT service)
if(CHUTE_MPI)
  # Beside chuted, where it looks for it (runs on MPI processes).
  install(TARGETS chute-ranks RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT service)
endif()
install(DIRECTORY examples/ DESTINATION ${CMAKE_INSTALL_DATADIR}/chute/examples USE_SOURCE_PERMISSIONS
        COMPONENT service PATTERN "*.py" EXCLUDE)
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT service)
# The config and the unit go where Debian keeps them, whatever the prefix
# (DESTDIR=... cmake --install build stages them elsewhere).
install(FILES deploy/package/chuted.conf DESTINATION /etc/chute COMPONENT service)
install(FILES deploy/package/chuted.service DESTINATION /lib/systemd/system COMPONENT service)
install(DIRECTORY python/chute DESTINATION ${CHUTE_PYTHON_INSTALL_DIR} COMPONENT python
        PATTERN "__pycache__" EXCLUDE PATTERN "page" EXCLUDE)
install(DIRECTORY ${PROJECT_BINARY_DIR}/python/chute/v1 DESTINATION ${CHUTE_PYTHON_INSTALL_DIR}/chute
        COMPONENT python FILES_MATCHING PATTERN "*.py")
# The dashboard (chute.web): its launcher, and its page's bundle (page/ is
# its source) where it was built (target chute_web_page; absent without npm).
install(PROGRAMS python/bin/chute-web DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT python)
install(DIRECTORY ${PROJECT_BINARY_DIR}/python/chute/web/static DESTINATION ${CHUTE_PYTHON_INSTALL_DIR}/chute/web
        COMPONENT python OPTIONAL PATTERN "*.map" EXCLUDE)
# The examples written in Python go with the package they need.
file(GLOB CHUTE_PYTHON_EXAMPLES ${PROJECT_SOURCE_DIR}/examples/*.py)
install(PROGRAMS ${CHUTE_PYTHON_EXAMPLES} DESTINATION ${CMAKE_INSTALL_DATADIR}/chute/examples COMPONENT python)

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME chute-flow)
set(CPACK_PACKAGE_CONTACT "chute-flow developers")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "DEM simulation of granular chute flow, served over ZeroMQ")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL service python)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_SERVICE_PACKAGE_NAME chute-flow)
set(CPACK_COMPONENT_SERVICE_DESCRIPTION
    "DEM simulation of granular chute flow, served over ZeroMQ\n chuted (the service), chutectl (its command line) and chute-run; examples, the config and the systemd unit.")
set(CPACK_DEBIAN_SERVICE_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_SERVICE_PACKAGE_SUGGESTS python3-chute-flow)
# mpirun, for runs on MPI processes (Scene.processes > 1).
set(CPACK_DEBIAN_SERVICE_PACKAGE_RECOMMENDS openmpi-bin)
set(CPACK_DEBIAN_SERVICE_PACKAGE_CONTROL_EXTRA ${PROJECT_SOURCE_DIR}/deploy/package/conffiles)
set(CPACK_DEBIAN_PYTHON_PACKAGE_NAME python3-chute-flow)
set(CPACK_COMPONENT_PYTHON_DESCRIPTION
    "Python client and analysis of the chute-flow DEM service\n chute.client (commands and stream of chuted), chute.recording, and chute.analysis (measures, stationarity, flow line, profiles, figures).")
set(CPACK_DEBIAN_PYTHON_PACKAGE_ARCHITECTURE all)
set(CPACK_DEBIAN_PYTHON_PACKAGE_SECTION python)
set(CPACK_DEBIAN_PYTHON_PACKAGE_DEPENDS
    "python3 (>= 3.11), python3-numpy, python3-scipy, python3-matplotlib, python3-h5py, python3-zmq, python3-protobuf, python3-aiohttp")
include(CPack)
