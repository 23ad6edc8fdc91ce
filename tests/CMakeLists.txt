find_package(GTest REQUIRED)
include(GoogleTest)

# One executable per suite. Suites labelled "physics-long" are the long
# validation runs, left out of the default `ctest` run (see README).
# LIBS: further libraries the suite links (for example chute_io).
function(chute_test name)
  cmake_parse_arguments(ARG "" "LABEL" "LIBS" ${ARGN})
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE chute_engine chute_warnings GTest::gtest_main ${ARG_LIBS})
  if(NOT ARG_LABEL)
    set(ARG_LABEL unit)
  endif()
  # ctest runs the unit suites side by side on all cores; each gets one
  # thread (test_threads sets its own counts), so threads never outnumber
  # cores. The physics-long suites run one at a time (README) on all cores.
  if(ARG_LABEL STREQUAL "physics-long")
    gtest_discover_tests(${name} PROPERTIES LABELS ${ARG_LABEL} DISCOVERY_TIMEOUT 60 TIMEOUT 3600)
  else()
    gtest_discover_tests(${name} PROPERTIES LABELS ${ARG_LABEL} ENVIRONMENT OMP_NUM_THREADS=1 DISCOVERY_TIMEOUT 60)
  endif()
endfunction()

chute_test(test_neighbour_list)
chute_test(test_scene)
chute_test(test_contact_law)
chute_test(test_accuracy)
chute_test(test_linear_law)
chute_test(test_extremes)
chute_test(test_extremes_long LABEL extremes)
chute_test(test_lammps_data LIBS chute_io)
chute_test(test_conservation)
chute_test(test_flow)
chute_test(test_base_slip LABEL physics-long)
chute_test(test_restart)
chute_test(test_depth_profile)
# The I/O suites also call HDF5 directly, to inspect and to damage files.
find_package(HDF5 REQUIRED COMPONENTS C)
chute_test(test_checkpoint LIBS chute_io HDF5::HDF5)
chute_test(test_snapshot LIBS chute_io HDF5::HDF5)
# What a scene will need, estimated before it is built, against built scenes.
chute_test(test_memory_estimate LIBS chute_io)
chute_test(test_flow_state)
# The measures' definitions against the test series the Python analysis also reads.
find_package(tomlplusplus REQUIRED)
chute_test(test_measures_series LIBS tomlplusplus::tomlplusplus)
target_compile_definitions(test_measures_series PRIVATE CHUTE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
chute_test(test_steady_flow LABEL physics-long)
chute_test(test_thick_settle LABEL physics-long)
chute_test(test_threads)
chute_test(test_scene_files LIBS chute_scenefile)
chute_test(test_event_log LIBS chute_eventlog)
# The dispatcher with recorders for its clients and runs: no socket made.
chute_test(test_dispatcher LIBS chute_server)
chute_test(test_server LIBS chute_server)
chute_test(test_server_process LIBS chute_server)
target_compile_definitions(test_server_process PRIVATE CHUTED_PATH="$<TARGET_FILE:chuted>")
add_dependencies(test_server_process chuted)
# The run directory on a disk that fills up, and an injected write failure.
chute_test(test_disk_full LIBS chute_server)
target_compile_definitions(test_disk_full PRIVATE CHUTED_PATH="$<TARGET_FILE:chuted>")
add_dependencies(test_disk_full chuted)
# The kill -9 soak: the real chuted killed at random 20 times during runs (RELIABILITY.md).
chute_test(test_kill_soak LIBS chute_server)
target_compile_definitions(test_kill_soak PRIVATE CHUTED_PATH="$<TARGET_FILE:chuted>")
add_dependencies(test_kill_soak chuted)
chute_test(test_client LIBS chute_client chute_io)
# Seeded random inputs for every reader of outside input (RELIABILITY.md).
chute_test(test_fuzz LIBS chute_server chute_client chute_io)
target_compile_definitions(test_fuzz PRIVATE CHUTE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
chute_test(test_campaign_file LIBS chute_client)
# The service end to end: chuted and chutectl as child processes.
chute_test(test_service LIBS chute_server chute_client chute_io HDF5::HDF5)
target_compile_definitions(test_service PRIVATE CHUTED_PATH="$<TARGET_FILE:chuted>" CHUTECTL_PATH="$<TARGET_FILE:chutectl>")
add_dependencies(test_service chuted chutectl)
# The same protocol twice gives the same recording (chuted and chutectl as children).
chute_test(test_protocol_repeat LIBS chute_server HDF5::HDF5)
target_compile_definitions(test_protocol_repeat PRIVATE CHUTED_PATH="$<TARGET_FILE:chuted>"
  CHUTECTL_PATH="$<TARGET_FILE:chutectl>" CHUTE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(test_protocol_repeat chuted chutectl)
# The campaign soak: many small points over two servers killed at random,
# their client killed, their disk filled and freed (RELIABILITY.md). The
# short one is in the default suite; the hour-long one runs on purpose:
#   ctest --test-dir build -L soak
add_executable(test_campaign_soak test_campaign_soak.cpp)
target_link_libraries(test_campaign_soak PRIVATE chute_engine chute_warnings GTest::gtest_main chute_server)
target_compile_definitions(test_campaign_soak PRIVATE CHUTED_PATH="$<TARGET_FILE:chuted>"
  CHUTECTL_PATH="$<TARGET_FILE:chutectl>")
add_dependencies(test_campaign_soak chuted chutectl)
add_test(NAME CampaignSoak.Short COMMAND test_campaign_soak)
set_tests_properties(CampaignSoak.Short PROPERTIES LABELS service TIMEOUT 300
  ENVIRONMENT "OMP_NUM_THREADS=1;CHUTE_CAMPAIGN_SOAK_POINTS=8;CHUTE_CAMPAIGN_SOAK_VARIANTS=3;CHUTE_CAMPAIGN_SOAK_EVERY=1")
add_test(NAME CampaignSoak.Hour COMMAND nice -n 15 $<TARGET_FILE:test_campaign_soak>)
set_tests_properties(CampaignSoak.Hour PROPERTIES LABELS soak TIMEOUT 14400 RUN_SERIAL TRUE
  ENVIRONMENT "OMP_NUM_THREADS=1;CHUTE_CAMPAIGN_SOAK_SECONDS=3600;CHUTE_CAMPAIGN_SOAK_POINTS=120;CHUTE_CAMPAIGN_SOAK_VARIANTS=12;CHUTE_CAMPAIGN_SOAK_EVERY=8")
# A campaign over two servers behind a faulty network (netfault/fault_proxy.py:
# delay, held-back chunks, resets, a 30 s partition; RELIABILITY.md). About
# 2 minutes, so not in the default suite: ctest --test-dir build -L netfault
find_package(HDF5 REQUIRED COMPONENTS C)
add_executable(test_netfault_campaign test_netfault_campaign.cpp)
target_link_libraries(test_netfault_campaign PRIVATE chute_engine chute_warnings GTest::gtest_main chute_server
  HDF5::HDF5)
target_compile_definitions(test_netfault_campaign PRIVATE CHUTED_PATH="$<TARGET_FILE:chuted>"
  CHUTECTL_PATH="$<TARGET_FILE:chutectl>" NETFAULT_PROXY="${CMAKE_CURRENT_SOURCE_DIR}/netfault/fault_proxy.py")
add_dependencies(test_netfault_campaign chuted chutectl)
add_test(NAME NetFault.Campaign COMMAND test_netfault_campaign)
set_tests_properties(NetFault.Campaign PROPERTIES LABELS "netfault;soak" TIMEOUT 1200 RUN_SERIAL TRUE
  ENVIRONMENT OMP_NUM_THREADS=1)
# One run shared among MPI ranks against the same run on one process, bit
# for bit (mpi/domain_bits.cpp): 1-4 ranks (oversubscribed on two cores)
# times 1 and 2 threads, and a 2 x 2 grid of domains. As root (CI), Open MPI
# needs to be told that is meant.
if(CHUTE_MPI)
  chute_test(test_domain_grid LIBS chute_engine_mpi)
  add_executable(test_mpi_bits mpi/domain_bits.cpp)
  target_link_libraries(test_mpi_bits PRIVATE chute_engine_mpi chute_warnings GTest::gtest)
  target_include_directories(test_mpi_bits PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  set(chute_mpirun ${MPIEXEC_EXECUTABLE} --oversubscribe ${MPIEXEC_NUMPROC_FLAG})
  set(chute_mpi_env OMP_WAIT_POLICY=passive OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
      OMPI_MCA_btl_vader_single_copy_mechanism=none)
  foreach(ranks 1 2 3 4)
    foreach(threads 1 2)
      set(name Mpi.SameBitsOn${ranks}RanksWith${threads}Threads)
      add_test(NAME ${name} COMMAND ${chute_mpirun} ${ranks} $<TARGET_FILE:test_mpi_bits>)
      set_tests_properties(${name} PROPERTIES LABELS unit TIMEOUT 900 PROCESSORS 2
        ENVIRONMENT "${chute_mpi_env};OMP_NUM_THREADS=${threads}")
    endforeach()
  endforeach()
  # Each rank above kParallelMinimum, so that its loops run on its threads.
  add_test(NAME Mpi.SameBitsThreadedOn2Ranks COMMAND ${chute_mpirun} 2 $<TARGET_FILE:test_mpi_bits> --n 5000 --lx 20)
  set_tests_properties(Mpi.SameBitsThreadedOn2Ranks PROPERTIES LABELS unit TIMEOUT 900 PROCESSORS 2
    ENVIRONMENT "${chute_mpi_env};OMP_NUM_THREADS=2")
  # The linear law without friction (no histories) on a sparse base of
  # spheres twice as large (the halo set by them), at `balanced` (the
  # linear law's stability limit is below `fast`'s step).
  add_test(NAME Mpi.SameBitsLinearFrictionlessOnASparseBase
           COMMAND ${chute_mpirun} 3 $<TARGET_FILE:test_mpi_bits> --law linear --mu 0 --base sparse --base-diameter 2 --accuracy balanced)
  set_tests_properties(Mpi.SameBitsLinearFrictionlessOnASparseBase PROPERTIES LABELS unit TIMEOUT 900 PROCESSORS 2
    ENVIRONMENT "${chute_mpi_env};OMP_NUM_THREADS=1")
  add_test(NAME Mpi.ChuteRunUnderMpirun
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi/chute_run_shared.sh ${CMAKE_BINARY_DIR} ${MPIEXEC_EXECUTABLE})
  set_tests_properties(Mpi.ChuteRunUnderMpirun PROPERTIES LABELS unit TIMEOUT 900 PROCESSORS 2
    ENVIRONMENT "${chute_mpi_env}")
  # chuted hosting runs on MPI ranks (Scene.processes): the same stream and
  # final state as in chuted's process; a rank killed -9, and chuted killed
  # -9, lose nothing acknowledged.
  add_test(NAME Mpi.ChutedRunsOnRanks
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi/chuted_ranks.sh ${CMAKE_BINARY_DIR} ${MPIEXEC_EXECUTABLE})
  set_tests_properties(Mpi.ChutedRunsOnRanks PROPERTIES LABELS unit TIMEOUT 900 PROCESSORS 2
    ENVIRONMENT "${chute_mpi_env}")
  # Under a Slurm allocation (a one-node cluster made by the test): srun,
  # salloc mpirun, and chuted's run on ranks inside an allocation.
  add_test(NAME Mpi.UnderASlurmAllocation
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi/slurm_single_node.sh ${CMAKE_BINARY_DIR} ${MPIEXEC_EXECUTABLE})
  set_tests_properties(Mpi.UnderASlurmAllocation PROPERTIES LABELS unit TIMEOUT 900 PROCESSORS 2 SKIP_RETURN_CODE 77
    ENVIRONMENT "${chute_mpi_env}")
  add_test(NAME Mpi.TwoHostsOverTcp
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi/two_hosts_netns.sh ${CMAKE_BINARY_DIR} ${MPIEXEC_EXECUTABLE})
  set_tests_properties(Mpi.TwoHostsOverTcp PROPERTIES LABELS unit TIMEOUT 900 PROCESSORS 2 SKIP_RETURN_CODE 77
    ENVIRONMENT "${chute_mpi_env}")
  add_test(NAME Mpi.SameBitsOnA2x2Grid COMMAND ${chute_mpirun} 4 $<TARGET_FILE:test_mpi_bits> --domains 2x2)
  set_tests_properties(Mpi.SameBitsOnA2x2Grid PROPERTIES LABELS unit TIMEOUT 900 PROCESSORS 2
    ENVIRONMENT "${chute_mpi_env};OMP_NUM_THREADS=1")
endif()
# A campaign over two servers, a killed client and a killed server.
chute_test(test_campaign LIBS chute_server HDF5::HDF5)
target_compile_definitions(test_campaign PRIVATE CHUTED_PATH="$<TARGET_FILE:chuted>"
  CHUTECTL_PATH="$<TARGET_FILE:chutectl>")
add_dependencies(test_campaign chuted chutectl)
# Scheduled commands, holds, forks and the queue against the real chuted.
chute_test(test_schedule LIBS chute_server)
target_compile_definitions(test_schedule PRIVATE CHUTED_PATH="$<TARGET_FILE:chuted>")
add_dependencies(test_schedule chuted)
# The command-line promises (exit codes, --version, pure --json) of every binary.
add_test(NAME CommandLine.KeepsItsWord
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_keeps_its_word.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR})
set_tests_properties(CommandLine.KeepsItsWord PROPERTIES LABELS unit ENVIRONMENT OMP_NUM_THREADS=1)

# The campaign driver (campaigns/run.py) end to end on a two-point campaign.
add_test(NAME Campaigns.DriverSummarisesEachPointAndResumes
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/campaign_driver.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR})
set_tests_properties(Campaigns.DriverSummarisesEachPointAndResumes PROPERTIES LABELS unit)

# The libraries' public boundaries (no engine header in the client, no
# internal header used outside its library; the Python package's analysis and
# client side import nothing of each other).
add_test(NAME Boundaries.Includes COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_boundaries.py ${PROJECT_SOURCE_DIR})
set_tests_properties(Boundaries.Includes PROPERTIES LABELS unit)

# The C++ sources follow .clang-format.
add_test(NAME Format.ClangFormat COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_format.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(Format.ClangFormat PROPERTIES LABELS unit)

# CURVE authentication, with a second host simulated in a network namespace
# (root; skipped where a namespace cannot be made).
add_test(NAME Service.CurveAuthAcrossANamespace COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/curve_auth_netns.sh ${PROJECT_BINARY_DIR})
set_tests_properties(Service.CurveAuthAcrossANamespace PROPERTIES LABELS unit SKIP_RETURN_CODE 77 TIMEOUT 300)

# The two .debs (the service's without Python, the Python package's) and the
# systemd unit (cpack, dpkg-deb, systemd-analyze).
add_test(NAME Package.DebAndUnit COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/package_check.sh ${PROJECT_BINARY_DIR})
set_tests_properties(Package.DebAndUnit PROPERTIES LABELS package TIMEOUT 300)
# The Python package as a wheel (python/pyproject.toml) installed with pip
# into a virtual environment, at the CMake project's version.
add_test(NAME Package.PythonWheel
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/python_package_check.sh ${PROJECT_BINARY_DIR} ${PROJECT_VERSION})
set_tests_properties(Package.PythonWheel PROPERTIES LABELS package TIMEOUT 300)

# The .deb installed with apt-get on a clean Debian 12 (debootstrap chroot):
# root, the Debian archive and minutes, so on purpose only.
add_test(NAME Package.InstallsOnCleanDebian
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/package_install_chroot.sh ${PROJECT_BINARY_DIR})
set_tests_properties(Package.InstallsOnCleanDebian PROPERTIES LABELS package-install TIMEOUT 1200 RUN_SERIAL TRUE)

# The Containerfile built with Docker and its chuted run: a Docker daemon and
# a full build, so on purpose only.
add_test(NAME Package.ContainerBuildsAndRuns
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/container_check.sh ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
set_tests_properties(Package.ContainerBuildsAndRuns PROPERTIES LABELS container TIMEOUT 3600 RUN_SERIAL TRUE)

# The READMEs' examples as written: they name build/ and the default ports,
# so only for the tree in <source>/build, and alone (RUN_SERIAL).
if(PROJECT_BINARY_DIR STREQUAL "${PROJECT_SOURCE_DIR}/build")
  add_test(NAME Readme.Examples COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/readme_examples.sh ${PROJECT_SOURCE_DIR})
  set_tests_properties(Readme.Examples PROPERTIES LABELS readme RUN_SERIAL TRUE TIMEOUT 900)
endif()

add_test(NAME Chutectl.Plot COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/chutectl_plot.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(Chutectl.Plot PROPERTIES LABELS unit)

# The Python package (python/chute: the client and chute.analysis) with Debian's interpreter and its
# numpy, scipy, matplotlib and h5py (deploy/install-deps.sh), not whatever
# python3 comes first on PATH.
find_program(CHUTE_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT CHUTE_PYTHON)
  find_program(CHUTE_PYTHON NAMES python3 REQUIRED)
endif()
add_test(NAME Python.Unit
         COMMAND ${CHUTE_PYTHON} -m unittest discover -s ${PROJECT_SOURCE_DIR}/python/tests -v)
set_tests_properties(Python.Unit PROPERTIES LABELS unit
                     ENVIRONMENT "PYTHONPATH=${PROJECT_SOURCE_DIR}/python;PYTHONDONTWRITEBYTECODE=1")

# check_boundaries.py's rule on the Python package's rooms fails where an
# import crosses between chute.analysis and the client side (small trees).
add_test(NAME Boundaries.PythonRoomsRule
         COMMAND ${CHUTE_PYTHON} -m unittest discover -s ${CMAKE_CURRENT_SOURCE_DIR} -p test_check_boundaries.py -v)
set_tests_properties(Boundaries.PythonRoomsRule PROPERTIES LABELS unit ENVIRONMENT PYTHONDONTWRITEBYTECODE=1)

# chute.client against a real chuted, and snapshot series read with meshio:
# the schema compiled to Python by proto/ (${CHUTE_PYTHON_PROTO_DIR}) and
# the built server, chutectl and chute-run.
add_test(NAME Python.Client
         COMMAND ${CHUTE_PYTHON} -m unittest discover -s ${CMAKE_CURRENT_SOURCE_DIR}/python_service -v)
set_tests_properties(Python.Client PROPERTIES LABELS service TIMEOUT 300
                     ENVIRONMENT "PYTHONPATH=${PROJECT_SOURCE_DIR}/python:${CHUTE_PYTHON_PROTO_DIR};CHUTE_BUILD_DIR=${PROJECT_BINARY_DIR};PYTHONDONTWRITEBYTECODE=1")

# The dashboard (chute-web) in Debian's headless Chromium against a real
# chuted: profiles drawn, the tilt control, the refusals, a reconnect; prints
# the latency and keeps screenshots in <build>/browser. About 30 s. Skipped
# (and says why) without chromium or without the page (target chute_web_page).
add_test(NAME Browser.Dashboard
         COMMAND ${CHUTE_PYTHON} -m unittest discover -s ${CMAKE_CURRENT_SOURCE_DIR}/browser -v)
set_tests_properties(Browser.Dashboard PROPERTIES LABELS "service;browser" TIMEOUT 300
                     SKIP_REGULAR_EXPRESSION "OK \\(skipped="
                     ENVIRONMENT "PYTHONPATH=${PROJECT_SOURCE_DIR}/python:${CHUTE_PYTHON_PROTO_DIR}:${CMAKE_CURRENT_SOURCE_DIR}/browser;CHUTE_BUILD_DIR=${PROJECT_BINARY_DIR};PYTHONDONTWRITEBYTECODE=1")

# Under a sanitizer the project's code runs 5-40 times slower: each fixed
# limit of the tests added here is given ten times its time (CampaignSoak.Short,
# 300 s in the release build, ran past 300 s under AddressSanitizer).
if(CHUTE_SANITIZE)
  get_property(chute_tests DIRECTORY PROPERTY TESTS)
  foreach(test IN LISTS chute_tests)
    get_test_property(${test} TIMEOUT limit)
    if(limit)
      math(EXPR limit "${limit} * 10")
      set_tests_properties(${test} PROPERTIES TIMEOUT ${limit})
    endif()
  endforeach()
endif()

if(CHUTE_FUZZ)
  add_subdirectory(fuzz)
endif()
