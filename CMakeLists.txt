cmake_minimum_required(VERSION 3.18)
project(eilc VERSION 0.1.0 LANGUAGES C)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(EILC_WERROR "Treat warnings as errors" OFF)
option(EILC_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(EILC_FAULT_INJECTION "Also build eilc-fault, whose n-th allocation, write, rename or sync fails (tests/fault)" OFF)

set(EILC_WARNINGS -Wall -Wextra -Wpedantic -Wconversion -Wshadow -Wstrict-prototypes)
if(EILC_WERROR)
  list(APPEND EILC_WARNINGS -Werror)
endif()
if(EILC_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# POSIX.1-2008 interfaces (mkstemp, fdopen, fsync, sigaction, clock_gettime) with C11.
add_compile_definitions(_POSIX_C_SOURCE=200809L)

find_package(PkgConfig REQUIRED)
pkg_check_modules(YAML REQUIRED IMPORTED_TARGET yaml-0.1)
find_path(LAPACKE_INCLUDE_DIR lapacke.h REQUIRED)
find_library(LAPACKE_LIBRARY lapacke REQUIRED)
find_library(OPENBLAS_LIBRARY openblas REQUIRED)
find_path(CBLAS_INCLUDE_DIR cblas.h PATHS /usr/include/x86_64-linux-gnu/openblas-pthread REQUIRED)
find_package(Threads REQUIRED)

# The library: every module under src/ (one folder a wing) except the command-line front end's
# main. Private headers are named by their wing ("plants/plant.h"); include/eilc/ holds the
# public ones.
file(GLOB_RECURSE EILC_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/*.c)
list(REMOVE_ITEM EILC_SOURCES ${PROJECT_SOURCE_DIR}/src/cli/cli.c ${PROJECT_SOURCE_DIR}/src/cli/mkman.c)
add_library(eilc_core STATIC ${EILC_SOURCES})
# PUBLIC: include/ alone (what a program linking the library sees); the modules' own headers
# are private, named by their wing from src/.
target_include_directories(eilc_core PUBLIC ${PROJECT_SOURCE_DIR}/include
                                     PRIVATE ${PROJECT_SOURCE_DIR}/src ${LAPACKE_INCLUDE_DIR}
                                     ${CBLAS_INCLUDE_DIR})
# No a*b + c contracted to a fused multiply-add, even where CMAKE_C_FLAGS add -march=native: the
# same numbers on every x86-64 processor (docs/definition.md §8.2 and the AVX2 kernels' bits
# depend on it; the default x86-64 target has no FMA, so this changes nothing there).
target_compile_options(eilc_core PRIVATE ${EILC_WARNINGS} -ffp-contract=off)
target_compile_definitions(eilc_core PUBLIC EILC_VERSION="${PROJECT_VERSION}")
target_link_libraries(eilc_core PUBLIC PkgConfig::YAML ${LAPACKE_LIBRARY} ${OPENBLAS_LIBRARY} ${CMAKE_DL_LIBS}
                                       Threads::Threads m)

add_executable(eilc src/cli/cli.c)
target_compile_options(eilc PRIVATE ${EILC_WARNINGS})
target_include_directories(eilc PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(eilc PRIVATE eilc_core)
# The executable's _exit and _Exit are exported, so that a plugin's calls bind to them
# (src/cli/crash.c: one inside a plugin is a failure with a message, not an exit).
set(EILC_EXPORTS "LINKER:--dynamic-list=${PROJECT_SOURCE_DIR}/src/cli/crash.exports")
target_link_options(eilc PRIVATE ${EILC_EXPORTS})

# The man page eilc.1, written at build time from the table of commands and options that the
# parsers and `eilc COMMAND --help` use (src/cli/commands.c): one text.
add_executable(eilc_mkman src/cli/mkman.c src/cli/commands.c)
target_compile_options(eilc_mkman PRIVATE ${EILC_WARNINGS})
target_include_directories(eilc_mkman PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/include)
target_compile_definitions(eilc_mkman PRIVATE EILC_VERSION="${PROJECT_VERSION}")
target_link_libraries(eilc_mkman PRIVATE m)
set(EILC_MAN_PAGE ${CMAKE_BINARY_DIR}/eilc.1)
add_custom_command(OUTPUT ${EILC_MAN_PAGE} COMMAND eilc_mkman ${EILC_MAN_PAGE} DEPENDS eilc_mkman
                   COMMENT "Writing the man page eilc.1")
add_custom_target(eilc_man ALL DEPENDS ${EILC_MAN_PAGE})

# eilc with fault injection (tests/fault/fault.c, issue 15): GNU ld diverts eilc's own calls that
# allocate, write, rename and sync to the shim; tests/fault/sweep.sh fails each of them in turn.
if(EILC_FAULT_INJECTION)
  set(EILC_FAULT_WRAPPED malloc calloc realloc strdup aligned_alloc fwrite fputs fputc fprintf
      vfprintf printf fflush fclose write pwrite rename fsync fdatasync flock)
  list(TRANSFORM EILC_FAULT_WRAPPED PREPEND "-Wl,--wrap=")
  add_executable(eilc-fault src/cli/cli.c tests/fault/fault.c)
  target_compile_options(eilc-fault PRIVATE ${EILC_WARNINGS})
  target_include_directories(eilc-fault PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(eilc-fault PRIVATE eilc_core)
  target_link_options(eilc-fault PRIVATE ${EILC_FAULT_WRAPPED} ${EILC_EXPORTS})
endif()

# The benchmark of one ILC iteration's pieces (tools/bench.sh runs it; not a test).
add_executable(eilc_bench tools/eilc_bench.c)
target_compile_options(eilc_bench PRIVATE ${EILC_WARNINGS})
target_include_directories(eilc_bench PRIVATE ${PROJECT_SOURCE_DIR}/src ${CBLAS_INCLUDE_DIR})
target_link_libraries(eilc_bench PRIVATE eilc_core)

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()

# The constrained ILC update against the unconstrained one and OSQP (tools/bench.sh section 7;
# not a test). tests/qp_problem_io.h writes the problem for tools/bench_qp.py.
add_executable(eilc_bench_qp tools/eilc_bench_qp.c)
target_compile_options(eilc_bench_qp PRIVATE ${EILC_WARNINGS})
target_include_directories(eilc_bench_qp PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(eilc_bench_qp PRIVATE eilc_core m)

# The particle filter's particle-steps per second (tools/bench.sh section 6; not a test).
add_executable(eilc_bench_pf tools/eilc_bench_pf.c)
target_compile_options(eilc_bench_pf PRIVATE ${EILC_WARNINGS})
target_include_directories(eilc_bench_pf PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(eilc_bench_pf PRIVATE eilc_core m)
# Example plugin plants (include/eilc/plugin.h), built as loadable modules in
# build/examples/plugins/lib<name>.so; configs/plugins/*.yaml name them relative to their folder.
# A plugin needs only the header: no eilc library is linked into it.
function(eilc_plugin name src outdir)
  add_library(${name} MODULE ${src})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/include)
  target_compile_options(${name} PRIVATE ${EILC_WARNINGS})
  target_link_libraries(${name} PRIVATE m)
  set_target_properties(${name} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${outdir})
  add_dependencies(eilc ${name})
endfunction()
foreach(p flexible_joint pendulum two_link_flexible)
  eilc_plugin(${p} ${PROJECT_SOURCE_DIR}/examples/plugins/${p}.c ${CMAKE_BINARY_DIR}/examples/plugins)
endforeach()

# ---- install: cmake --install build --prefix P ------------------------------------------------
# bin/eilc; the public headers and the library of the public API (libeilc.a: eilc.h's functions,
# what tests/api/public_api.c links) with a pkg-config file eilc.pc (Cflags: a plugin needs only
# the header; Libs: the library and what it links); the man page; the example plugins (sources
# under share/eilc/examples/plugins, built under lib/eilc/plugins) and the example
# configurations under share/eilc/configs, whose plugin configurations name the installed
# libraries (relative to their folder, so the tree can move); the plotting and summary scripts
# under share/eilc/tools; the manual under share/doc/eilc. tests/install/install.sh checks it.
include(GNUInstallDirs)
set_target_properties(eilc_core PROPERTIES OUTPUT_NAME eilc)
install(TARGETS eilc RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS eilc_core ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES include/eilc/plugin.h include/eilc/error.h include/eilc/eilc.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/eilc)
install(FILES ${EILC_MAN_PAGE} DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)

# eilc.pc: the prefix from the file's own folder; the libraries libeilc.a needs, as the build
# found them (-L only outside the linker's own folders)
file(RELATIVE_PATH EILC_PC_UP /p/${CMAKE_INSTALL_LIBDIR}/pkgconfig /p)
string(REGEX REPLACE "/$" "" EILC_PC_UP "${EILC_PC_UP}")
set(EILC_PC_LIBS "")
foreach(lib ${LAPACKE_LIBRARY} ${OPENBLAS_LIBRARY})
  get_filename_component(dir ${lib} DIRECTORY)
  get_filename_component(name ${lib} NAME_WE)
  string(REGEX REPLACE "^lib" "" name ${name})
  list(FIND CMAKE_C_IMPLICIT_LINK_DIRECTORIES ${dir} implicit)
  if(implicit LESS 0)
    string(APPEND EILC_PC_LIBS " -L${dir}")
  endif()
  string(APPEND EILC_PC_LIBS " -l${name}")
endforeach()
string(REPLACE ";" " " yaml_ldflags "${YAML_LDFLAGS}")
string(APPEND EILC_PC_LIBS " ${yaml_ldflags}")
if(CMAKE_DL_LIBS)
  string(APPEND EILC_PC_LIBS " -l${CMAKE_DL_LIBS}")
endif()
string(APPEND EILC_PC_LIBS " -pthread -lm")
if(EILC_SANITIZE) # a library built with the sanitizers needs their runtimes in the program
  string(APPEND EILC_PC_LIBS " -fsanitize=address,undefined")
endif()
configure_file(${PROJECT_SOURCE_DIR}/eilc.pc.in ${CMAKE_BINARY_DIR}/eilc.pc @ONLY)
install(FILES ${CMAKE_BINARY_DIR}/eilc.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

# the example plugins and configurations
set(EILC_SHARE ${CMAKE_INSTALL_DATADIR}/eilc)
install(TARGETS flexible_joint pendulum two_link_flexible
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/eilc/plugins)
file(GLOB EILC_EXAMPLE_PLUGINS ${PROJECT_SOURCE_DIR}/examples/plugins/*.c)
install(FILES ${EILC_EXAMPLE_PLUGINS} DESTINATION ${EILC_SHARE}/examples/plugins)
file(GLOB EILC_EXAMPLE_CONFIGS ${PROJECT_SOURCE_DIR}/configs/*.yaml)
install(FILES ${EILC_EXAMPLE_CONFIGS} DESTINATION ${EILC_SHARE}/configs)
file(RELATIVE_PATH EILC_PLUGIN_REL /p/${EILC_SHARE}/configs/plugins /p/${CMAKE_INSTALL_LIBDIR}/eilc/plugins)
file(GLOB EILC_PLUGIN_CONFIGS ${PROJECT_SOURCE_DIR}/configs/plugins/*.yaml)
foreach(cfg ${EILC_PLUGIN_CONFIGS})
  get_filename_component(name ${cfg} NAME)
  file(READ ${cfg} text)
  string(REGEX REPLACE "library: [^\n]*/(lib[A-Za-z0-9_]+\\.so)" "library: ${EILC_PLUGIN_REL}/\\1" text "${text}")
  string(REPLACE "# The library is the one CMake builds in build/" "# The library is the one installed in ${CMAKE_INSTALL_LIBDIR}/eilc/plugins/" text "${text}")
  file(WRITE ${CMAKE_BINARY_DIR}/share/configs/plugins/${name} "${text}")
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${cfg})
  install(FILES ${CMAKE_BINARY_DIR}/share/configs/plugins/${name} DESTINATION ${EILC_SHARE}/configs/plugins)
endforeach()
install(PROGRAMS tools/plot_rho.py tools/plot_traces.py tools/plot_frequency.py tools/summary.py
                 tools/compare.py tools/python.sh
        DESTINATION ${EILC_SHARE}/tools)
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
file(GLOB EILC_DOCS ${PROJECT_SOURCE_DIR}/docs/*.md)
install(FILES ${EILC_DOCS} DESTINATION ${CMAKE_INSTALL_DOCDIR}/docs)
