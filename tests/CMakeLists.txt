# Unit tests: every tests/test_*.c is a cmocka program registered with ctest.
find_library(CMOCKA_LIBRARY cmocka REQUIRED)
find_path(CMOCKA_INCLUDE_DIR cmocka.h REQUIRED)

file(GLOB EILC_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.c)
foreach(src ${EILC_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src} ${CMAKE_CURRENT_SOURCE_DIR}/testutil.c)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR}
                                             ${CMOCKA_INCLUDE_DIR} ${LAPACKE_INCLUDE_DIR} ${CBLAS_INCLUDE_DIR})
  target_link_libraries(${name} PRIVATE eilc_core ${CMOCKA_LIBRARY})
  target_compile_options(${name} PRIVATE -Wall -Wextra $<$<BOOL:${EILC_WERROR}>:-Werror>)
  target_compile_definitions(${name} PRIVATE
    EILC_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
    EILC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    EILC_BINARY="$<TARGET_FILE:eilc>")
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES ENVIRONMENT "OPENBLAS_NUM_THREADS=1")
endforeach()

# the help and the man page against the table of commands (src/cli/commands.c)
target_compile_definitions(test_help PRIVATE EILC_MAN_PAGE="${EILC_MAN_PAGE}")
add_dependencies(test_help eilc_man eilc)

# The public API (include/eilc/eilc.h) as an outsider builds against it: include/ alone on the
# include path, and its numbers against eilc run's CSV (tests/api/).
add_executable(public_api ${CMAKE_CURRENT_SOURCE_DIR}/api/public_api.c)
target_link_libraries(public_api PRIVATE eilc_core)
target_compile_options(public_api PRIVATE -Wall -Wextra $<$<BOOL:${EILC_WERROR}>:-Werror>)
add_test(NAME public_api COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/api/public_api.sh $<TARGET_FILE:eilc>
                                 $<TARGET_FILE:public_api> ${PROJECT_SOURCE_DIR}/configs/paper.yaml)
set_tests_properties(public_api PROPERTIES ENVIRONMENT "OPENBLAS_NUM_THREADS=1")

# The install tree (issue 22): cmake --install into a temporary prefix, a plugin built out of the
# tree through pkg-config, the installed eilc on it, the public API linked by pkg-config --libs.
add_test(NAME install_tree COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install/install.sh ${CMAKE_COMMAND}
                                   ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(install_tree PROPERTIES ENVIRONMENT "OPENBLAS_NUM_THREADS=1")

# The scripts in tools/ on short runs' outputs, with the Python tools/python.sh picks
# (tests/tools/run.sh; exit 77, skipped, when no Python has numpy, PyYAML and matplotlib).
add_test(NAME tool_plots COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tools/run.sh test_plots.py $<TARGET_FILE:eilc>)
set_tests_properties(tool_plots PROPERTIES ENVIRONMENT "OPENBLAS_NUM_THREADS=1" SKIP_RETURN_CODE 77)
add_test(NAME tool_tables COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tools/run.sh test_tables.py $<TARGET_FILE:eilc>)
set_tests_properties(tool_tables PROPERTIES ENVIRONMENT "OPENBLAS_NUM_THREADS=1" SKIP_RETURN_CODE 77)

# The constrained ILC update (issue 20) against Clarabel and OSQP from PyPI: tests/qp_dump.c
# writes problems and both solvers' answers, tests/qp_reference.py solves them again
# (tests/qp_reference.sh; tools/pyenv.sh makes the virtual environment under build/ with pip).
add_executable(qp_dump qp_dump.c testutil.c)
target_include_directories(qp_dump PRIVATE ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR}
                                           ${CMOCKA_INCLUDE_DIR})
target_link_libraries(qp_dump PRIVATE eilc_core ${CMOCKA_LIBRARY})
target_compile_options(qp_dump PRIVATE -Wall -Wextra $<$<BOOL:${EILC_WERROR}>:-Werror>)
add_test(NAME qp_reference
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/qp_reference.sh $<TARGET_FILE:qp_dump> ${CMAKE_BINARY_DIR}/pyenv-qp)
set_tests_properties(qp_reference PROPERTIES ENVIRONMENT "OPENBLAS_NUM_THREADS=1" TIMEOUT 900)

# The C tool against the numpy implementation of docs/definition.md, run live on configurations without a
# checked-in CSV (tests/reference/check_live.sh; needs /usr/bin/python3 with numpy and PyYAML).
add_test(NAME numpy_reference_live
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/reference/check_live.sh $<TARGET_FILE:eilc>)
set_tests_properties(numpy_reference_live PROPERTIES ENVIRONMENT "OPENBLAS_NUM_THREADS=1")

# The constrained update against the numpy reference with Clarabel (tests/reference/
# check_constrained.sh: the checked-in CSVs, the reference run live, infeasible bounds; the virtual
# environment of tools/pyenv.sh, shared with qp_reference, plus /usr/bin/python3's PyYAML).
add_test(NAME numpy_reference_constrained
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/reference/check_constrained.sh $<TARGET_FILE:eilc>
                 ${CMAKE_BINARY_DIR}/pyenv-qp)
set_tests_properties(numpy_reference_constrained PROPERTIES ENVIRONMENT "OPENBLAS_NUM_THREADS=1"
                     TIMEOUT 900)

# Byte-for-byte outputs of every config, reference config, analyze, merge and rule-file message,
# recorded before the architecture refactor (tests/golden/golden.sh; `record` only on purpose).
add_test(NAME golden_outputs COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/golden/golden.sh check $<TARGET_FILE:eilc>)

# The Slurm recipe of docs/batches.md on a real one-node cluster (tests/slurm/array.sh, issue 14).
# The test starts and stops its own cluster (tools/slurm/local-cluster.sh, installing Slurm
# from Debian's packages when missing); exit 77 = skipped, only where Slurm cannot be
# installed. Label slurm: tools/test.sh leaves it out, .ci/run runs it (ctest -L slurm).
add_test(NAME slurm_array COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/slurm/array.sh $<TARGET_FILE:eilc>)
set_tests_properties(slurm_array PROPERTIES LABELS slurm SKIP_RETURN_CODE 77 TIMEOUT 300
                     ENVIRONMENT "OPENBLAS_NUM_THREADS=1")

# Fault injection (issue 15; a build with -DEILC_FAULT_INJECTION=ON, label fault): every
# allocation, write, rename and sync of a short resumed run and of a merge fails in turn
# (tests/fault/sweep.sh), and of step, simulate and evaluate (tests/fault/offline_sweep.sh),
# and signals arrive while a call hangs (tests/fault/signals.sh).
if(EILC_FAULT_INJECTION)
  # in two parts that ctest -j runs side by side: the allocations, and the writes, renames, syncs
  add_test(NAME fault_sweep_alloc COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fault/sweep.sh $<TARGET_FILE:eilc-fault> alloc)
  add_test(NAME fault_sweep_io COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fault/sweep.sh $<TARGET_FILE:eilc-fault> write rename sync)
  add_test(NAME fault_signals COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fault/signals.sh $<TARGET_FILE:eilc-fault>)
  # the same for step, simulate and evaluate: their outputs one set, the message true
  add_test(NAME fault_sweep_offline COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fault/offline_sweep.sh $<TARGET_FILE:eilc-fault>)
  set_tests_properties(fault_sweep_alloc fault_sweep_io fault_signals fault_sweep_offline PROPERTIES LABELS fault
                       TIMEOUT 900 ENVIRONMENT "OPENBLAS_NUM_THREADS=1")
endif()

# ILC on a real system (issue 12): the loop simulate -> step -> simulate ... equals eilc run
# byte for byte (u_k, rho, rmse, rmse_est), per plant, estimator and solver (tests/offline/loop.sh).
set(EILC_OFFLINE ${CMAKE_CURRENT_SOURCE_DIR}/offline)
set(EILC_PLUGIN_FJ "--set plant.library=${CMAKE_BINARY_DIR}/examples/plugins/libflexible_joint.so")
foreach(spec
    "joint_ekf_lifted|${EILC_OFFLINE}/joint.yaml|Test 1|3|--set ilc.solver=lifted"
    "joint_ekf_riccati|${EILC_OFFLINE}/joint.yaml|Test 1|3|--set ilc.solver=riccati"
    "lti_kf_lifted|${EILC_OFFLINE}/msd.yaml|kf|3|--set ilc.solver=lifted"
    "lti_kf_riccati|${PROJECT_SOURCE_DIR}/configs/joint_lti.yaml|Test 1|2|--set ilc.solver=riccati"
    "lti_stationary_lifted|${PROJECT_SOURCE_DIR}/configs/joint_lti.yaml|Test 4|2|--set ilc.solver=lifted --set estimator.type=stationary_kf"
    "lti_stationary_riccati|${EILC_OFFLINE}/msd.yaml|kf|2|--set ilc.solver=riccati --set estimator.type=stationary_kf"
    "lti_none_lifted|${EILC_OFFLINE}/msd_none.yaml|direct|3|--set ilc.solver=lifted"
    "lti_none_riccati|${EILC_OFFLINE}/msd_none.yaml|direct|3|--set ilc.solver=riccati"
    "joint_ekf_rts_riccati|${EILC_OFFLINE}/joint.yaml|Test 1|3|--set ilc.solver=riccati --set estimator.smoother=rts"
    "lti_kf_rts_lifted|${EILC_OFFLINE}/msd.yaml|kf|3|--set ilc.solver=lifted --set estimator.smoother=rts"
    "joint_ukf_riccati|${EILC_OFFLINE}/joint.yaml|Test 1|2|--set ilc.solver=riccati --set estimator.type=ukf"
    "joint_pf_lifted|${EILC_OFFLINE}/joint.yaml|Test 1|2|--set ilc.solver=lifted --set estimator.type=pf --set estimator.particles=200"
    "lti_ukf_lifted|${EILC_OFFLINE}/msd.yaml|kf|2|--set ilc.solver=lifted --set estimator.type=ukf"
    "joint_case_ukf|${EILC_OFFLINE}/joint_cases.yaml|ukf|2|--set ilc.solver=riccati"
    "joint_case_pf|${EILC_OFFLINE}/joint_cases.yaml|pf|2|--set ilc.solver=lifted"
    "joint_case_rts|${EILC_OFFLINE}/joint_cases.yaml|rts|2|--set ilc.solver=riccati"
    "lti_pf_riccati|${EILC_OFFLINE}/msd.yaml|kf|2|--set ilc.solver=riccati --set estimator.type=pf --set estimator.particles=300 --set estimator.resampling=stratified"
    # plugin plants: the flexible joint as a plugin (the library CMake built here), cases with
    # their own estimators, and the pendulum under a PID with the ILC added to the input
    "plugin_ekf_riccati|${PROJECT_SOURCE_DIR}/configs/plugins/flexible_joint.yaml|Test 1|3|--set ilc.solver=riccati ${EILC_PLUGIN_FJ}"
    "plugin_ekf_rts_lifted|${PROJECT_SOURCE_DIR}/configs/plugins/flexible_joint.yaml|Test 2|3|--set ilc.solver=lifted --set estimator.smoother=rts ${EILC_PLUGIN_FJ}"
    "plugin_ukf_lifted|${PROJECT_SOURCE_DIR}/configs/plugins/flexible_joint.yaml|Test 1|2|--set ilc.solver=lifted --set estimator.type=ukf ${EILC_PLUGIN_FJ}"
    "plugin_pf_riccati|${PROJECT_SOURCE_DIR}/configs/plugins/flexible_joint.yaml|Test 4|2|--set ilc.solver=riccati --set estimator.type=pf --set estimator.particles=200 ${EILC_PLUGIN_FJ}"
    "plugin_case_ukf|${EILC_OFFLINE}/plugin_cases.yaml|ukf|2|--set ilc.solver=riccati ${EILC_PLUGIN_FJ}"
    "plugin_case_pf|${EILC_OFFLINE}/plugin_cases.yaml|pf|2|--set ilc.solver=lifted ${EILC_PLUGIN_FJ}"
    "plugin_case_rts|${EILC_OFFLINE}/plugin_cases.yaml|rts|2|--set ilc.solver=riccati ${EILC_PLUGIN_FJ}"
    "plugin_pid_input_ukf_lifted|${PROJECT_SOURCE_DIR}/configs/plugins/pendulum.yaml|default|3|--set ilc.solver=lifted --set estimator.type=ukf --set controller.Ki=2.0 --set controller.injection=input --set plant.library=${CMAKE_BINARY_DIR}/examples/plugins/libpendulum.so"
    "plugin_pid_ekf_rts_riccati|${PROJECT_SOURCE_DIR}/configs/plugins/pendulum.yaml|default|3|--set ilc.solver=riccati --set estimator.smoother=rts --set controller.Ki=2.0 --set plant.library=${CMAKE_BINARY_DIR}/examples/plugins/libpendulum.so")
  string(REPLACE "|" ";" parts "${spec}")
  list(GET parts 0 name)
  list(GET parts 1 cfg)
  list(GET parts 2 cs)
  list(GET parts 3 iters)
  list(GET parts 4 sets)
  separate_arguments(sets UNIX_COMMAND "${sets}")
  add_test(NAME offline_loop_${name} COMMAND ${EILC_OFFLINE}/loop.sh $<TARGET_FILE:eilc> ${cfg} ${cs} ${iters} ${sets})
  set_tests_properties(offline_loop_${name} PROPERTIES ENVIRONMENT "OPENBLAS_NUM_THREADS=1")
endforeach()

# Bad logs (issue 12): the rule files tests/logs/bad/NAME.csv with their NAME.expect, and the
# outputs that are inputs, truth estimators, an EKF failing on a log (tests/logs/check_bad.sh).
add_test(NAME offline_bad_logs COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/logs/check_bad.sh $<TARGET_FILE:eilc>)
set_tests_properties(offline_bad_logs PROPERTIES ENVIRONMENT "OPENBLAS_NUM_THREADS=1")

# The step report is YAML that reads back (PyYAML) to the case name and the numbers, for names
# YAML would misread plain (tests/offline/report_yaml.py).
add_test(NAME offline_report_yaml COMMAND ${EILC_OFFLINE}/report_yaml.sh $<TARGET_FILE:eilc>)
set_tests_properties(offline_report_yaml PROPERTIES ENVIRONMENT "OPENBLAS_NUM_THREADS=1")

# A machine's files (issue 22): columns eilc does not use, log.columns and log.time_unit, a logged
# tau; the NIS's direction and per channel, step --trace and a JSON report, against computations
# in tests/offline/log_format.py (numpy, SciPy, the joint's equations of tests/reference/eilc_ref.py).
add_test(NAME offline_log_format COMMAND ${EILC_OFFLINE}/log_format.sh $<TARGET_FILE:eilc>)
set_tests_properties(offline_log_format PROPERTIES ENVIRONMENT "OPENBLAS_NUM_THREADS=1")

# A machine with an input delay: step --delay d converges, the NIS flags --delay 0 (tests/offline/delay.sh).
add_test(NAME offline_delay COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/offline/delay.sh $<TARGET_FILE:eilc>)
set_tests_properties(offline_delay PROPERTIES ENVIRONMENT "OPENBLAS_NUM_THREADS=1")
# Plugin plants (issue 13): the variants of tests/plugins/oscillator.c as loadable modules in
# build/tests/plugins/, and tests/plugins/plugins.sh through the binary, one ctest per aspect.
set(EILC_TEST_PLUGIN_DIR ${CMAKE_BINARY_DIR}/tests/plugins)
foreach(variant good wrong_jac bad_abi bad_sizes no_symbol no_f nan bad_default bad_name log_clash
        misbehave integrator)
  string(TOUPPER ${variant} v)
  if(v STREQUAL "NAN")
    set(v NAN_F)
  endif()
  add_library(oscillator_${variant} MODULE ${CMAKE_CURRENT_SOURCE_DIR}/plugins/oscillator.c)
  target_include_directories(oscillator_${variant} PRIVATE ${PROJECT_SOURCE_DIR}/include)
  target_compile_definitions(oscillator_${variant} PRIVATE VARIANT=${v})
  target_link_libraries(oscillator_${variant} PRIVATE m)
  if(variant STREQUAL "misbehave")
    # its faults are a real plugin's, not a sanitizer's reports (a sanitized build would end on
    # UBSan's own report of the null load or the division, before the fault)
    target_compile_options(oscillator_${variant} PRIVATE -fno-sanitize=all)
  endif()
  set_target_properties(oscillator_${variant} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${EILC_TEST_PLUGIN_DIR})
  add_dependencies(test_plugin oscillator_${variant})
  add_dependencies(test_plugin_elf oscillator_${variant})
endforeach()
foreach(t test_plugin test_plugin_elf)
  add_dependencies(${t} flexible_joint pendulum two_link_flexible)
  target_compile_definitions(${t} PRIVATE EILC_EXAMPLE_PLUGIN_DIR="${CMAKE_BINARY_DIR}/examples/plugins"
                                          EILC_TEST_PLUGIN_DIR="${EILC_TEST_PLUGIN_DIR}")
endforeach()
add_dependencies(test_offline_files flexible_joint)
target_compile_definitions(test_offline_files PRIVATE EILC_EXAMPLE_PLUGIN_DIR="${CMAKE_BINARY_DIR}/examples/plugins")
foreach(mode equals_builtin runs load_errors check_model nan smoother truncated misbehave)
  add_test(NAME plugin_${mode} COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/plugins/plugins.sh ${mode}
           $<TARGET_FILE:eilc> ${CMAKE_BINARY_DIR}/examples/plugins ${EILC_TEST_PLUGIN_DIR})
  set_tests_properties(plugin_${mode} PROPERTIES ENVIRONMENT "OPENBLAS_NUM_THREADS=1")
endforeach()

# eilc analyze on the learning laws and --frequency against an independent numpy computation
# (tests/analyze/check_laws.py; /usr/bin/python3 with numpy and PyYAML via tools/python.sh).
add_test(NAME analyze_laws
         COMMAND sh -c "\"$(${PROJECT_SOURCE_DIR}/tools/python.sh)\" ${CMAKE_CURRENT_SOURCE_DIR}/analyze/check_laws.py $<TARGET_FILE:eilc> ${CMAKE_CURRENT_SOURCE_DIR}/analyze/laws.yaml ${CMAKE_CURRENT_SOURCE_DIR}/reference/ref_frequency.py ${PROJECT_SOURCE_DIR}/configs/paper.yaml")
set_tests_properties(analyze_laws PROPERTIES ENVIRONMENT "OPENBLAS_NUM_THREADS=1")

# OUT.csv is a plain CSV (issue 22): pandas.read_csv and a plain CSV reader take it as it is, its
# effective file records its SHA-256 and size and whether it is complete (tests/batch/plain_csv.py).
add_test(NAME plain_csv COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/batch/plain_csv.sh $<TARGET_FILE:eilc>
                                ${PROJECT_SOURCE_DIR})
set_tests_properties(plain_csv PROPERTIES ENVIRONMENT "OPENBLAS_NUM_THREADS=1")

# --keep-going (issue 22): runs 0, 5 and 7 of 10 meet a numerical fault (the test oscillator's NaN
# above a threshold only their noise reaches); the others complete, the failed ones are named and
# treated as missing by the effective file, the summary, merge and --resume (tests/batch/keep_going.sh).
add_test(NAME keep_going COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/batch/keep_going.sh $<TARGET_FILE:eilc>
                                 ${PROJECT_SOURCE_DIR} ${EILC_TEST_PLUGIN_DIR})
set_tests_properties(keep_going PROPERTIES ENVIRONMENT "OPENBLAS_NUM_THREADS=1")

# Every array sized by the plant's real dimensions (issue 24): LTI plants with nu, nz = 1, 8, 9,
# 32, 64 and mixed sizes through run (both weightings, both solvers, which must agree to 1e-8;
# ukf, rts, stationary_kf for nz = 9, 32; pf with a weight floor for 9), analyze, simulate and
# step, and a plugin of the largest size (tests/plugins/chain.c, nx = nz = nu = 32) with
# check-model (tests/sizes/sizes.sh); label sizes; under tools/test.sh --sanitize a memory error
# fails it.
add_library(chain MODULE ${CMAKE_CURRENT_SOURCE_DIR}/plugins/chain.c)
target_include_directories(chain PRIVATE ${PROJECT_SOURCE_DIR}/include)
set_target_properties(chain PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${EILC_TEST_PLUGIN_DIR})
add_dependencies(eilc chain)
add_test(NAME sizes_lti COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/sizes/sizes.sh $<TARGET_FILE:eilc>
                                ${EILC_TEST_PLUGIN_DIR}/libchain.so)
set_tests_properties(sizes_lti PROPERTIES LABELS sizes TIMEOUT 600 ENVIRONMENT "OPENBLAS_NUM_THREADS=1")

# A particle filter's collapsing covariance (issue 24, tests/weights/collapse.sh): both solvers
# name the same t, covariance and span, not Wu + lambda; ilc.weight_floor makes it run; a
# failing run keeps the completed runs in the CSV.
add_test(NAME weights_collapse COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/weights/collapse.sh $<TARGET_FILE:eilc>)
set_tests_properties(weights_collapse PROPERTIES ENVIRONMENT "OPENBLAS_NUM_THREADS=1")
