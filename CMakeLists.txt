# foamd: a simulation server for two-dimensional foams coarsening by edge rupture.
cmake_minimum_required(VERSION 3.16)
project(foamd VERSION 0.2.0 LANGUAGES C)
# The version has one source, the line above: api/openapi.yaml's info.version must equal it.
file(STRINGS ${CMAKE_SOURCE_DIR}/api/openapi.yaml FOAM_API_VERSION REGEX "^  version: " LIMIT_COUNT 1)
if(NOT FOAM_API_VERSION STREQUAL "  version: ${PROJECT_VERSION}")
  message(FATAL_ERROR "api/openapi.yaml has '${FOAM_API_VERSION}' in info: make it ${PROJECT_VERSION}")
endif()

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
set(CMAKE_C_FLAGS_RELWITHDEBINFO "-O2 -g")
add_compile_options(-Wall -Wextra -Wpedantic)
add_compile_definitions(_POSIX_C_SOURCE=200809L FOAM_VERSION="${PROJECT_VERSION}")

# -DFOAM_SANITIZE=address,undefined (or thread) builds everything instrumented.
set(FOAM_SANITIZE "" CACHE STRING "sanitizers to build with, e.g. address,undefined")
option(FOAM_WERROR "treat warnings as errors" OFF)
if(FOAM_WERROR)
  add_compile_options(-Werror)
endif()
# -DFOAM_FUZZ=ON (with CMAKE_C_COMPILER=clang) builds the libFuzzer harnesses of tests/fuzz.
option(FOAM_FUZZ "build the libFuzzer harnesses (clang)" OFF)
if(FOAM_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
if(FOAM_SANITIZE)
  add_compile_options(-fsanitize=${FOAM_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${FOAM_SANITIZE})
endif()

find_package(PkgConfig REQUIRED)
pkg_check_modules(MHD REQUIRED IMPORTED_TARGET libmicrohttpd)
pkg_check_modules(JANSSON REQUIRED IMPORTED_TARGET jansson)
pkg_check_modules(GSL REQUIRED IMPORTED_TARGET gsl)
pkg_check_modules(FFTW REQUIRED IMPORTED_TARGET fftw3)
pkg_check_modules(CURL REQUIRED IMPORTED_TARGET libcurl)
pkg_check_modules(SQLITE REQUIRED IMPORTED_TARGET sqlite3)
# GnuTLS (libgnutls28-dev, which libmicrohttpd-dev already pulls in): the HTTPS certificate
# callback of server/tls.c, which lets SIGHUP replace the certificate.
pkg_check_modules(GNUTLS REQUIRED IMPORTED_TARGET gnutls)
find_package(Threads REQUIRED)

# core: the models; no HTTP, no JSON.
file(GLOB FOAM_CORE_SRC CONFIGURE_DEPENDS core/*.c core/base/*.c core/foam/*.c core/network/*.c)
add_library(foamcore STATIC ${FOAM_CORE_SRC})
# CVODE's vector operations (elementwise loops over n_max entries) vectorised by GCC's
# dynamic cost model, which checks at run time that the vectors do not overlap; each entry
# is computed as in the scalar loop (no reassociation: the reductions stay scalar), so the
# results are the same bit for bit.
if(CMAKE_C_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(core/ode_cvode.c PROPERTIES COMPILE_OPTIONS -fvect-cost-model=dynamic)
endif()
target_include_directories(foamcore PUBLIC core core/base core/foam core/network)
target_link_libraries(foamcore PUBLIC PkgConfig::GSL PkgConfig::FFTW Threads::Threads m)
# SUNDIALS CVODE (Debian libsundials-dev, no pkg-config file): the kinetic "cvode" stepper.
find_path(SUNDIALS_INCLUDE_DIR cvode/cvode.h)
find_library(SUNDIALS_CVODE_LIB sundials_cvode)
find_library(SUNDIALS_NVEC_LIB sundials_nvecserial)
find_library(SUNDIALS_SPGMR_LIB sundials_sunlinsolspgmr)
if(NOT SUNDIALS_INCLUDE_DIR OR NOT SUNDIALS_CVODE_LIB OR NOT SUNDIALS_NVEC_LIB OR NOT SUNDIALS_SPGMR_LIB)
  message(FATAL_ERROR "SUNDIALS CVODE not found: install libsundials-dev (scripts/install-deps)")
endif()
target_include_directories(foamcore PUBLIC ${SUNDIALS_INCLUDE_DIR})
target_link_libraries(foamcore PUBLIC ${SUNDIALS_CVODE_LIB} ${SUNDIALS_SPGMR_LIB} ${SUNDIALS_NVEC_LIB})

# codec: the JSON codec of model requests, ensemble specs, results and provenance, shared by
# the daemon and foam-ensemble so that both read and write the same bytes.
file(GLOB FOAM_CODEC_SRC CONFIGURE_DEPENDS codec/*.c)
add_library(foamcodec STATIC ${FOAM_CODEC_SRC})
target_include_directories(foamcodec PUBLIC codec)
target_link_libraries(foamcodec PUBLIC foamcore PkgConfig::JANSSON)

# server: the daemon, as a library (everything but main.c) that foamd, the in-process tests and
# the fuzzers link.
# GET /v1/openapi.yaml serves the description as it was at build time.
add_custom_command(OUTPUT ${CMAKE_BINARY_DIR}/openapi_yaml.c
  COMMAND ${CMAKE_COMMAND} -DIN=${CMAKE_SOURCE_DIR}/api/openapi.yaml
          -DOUT=${CMAKE_BINARY_DIR}/openapi_yaml.c -DNAME=foamd_openapi_yaml
          -P ${CMAKE_SOURCE_DIR}/cmake/embed.cmake
  DEPENDS ${CMAKE_SOURCE_DIR}/api/openapi.yaml ${CMAKE_SOURCE_DIR}/cmake/embed.cmake
  COMMENT "Embedding api/openapi.yaml")
# the dashboard (ui/) compiled in as C arrays, regenerated when a file of it changes
file(GLOB FOAM_UI_FILES CONFIGURE_DEPENDS ui/*.html ui/*.js ui/*.css)
add_custom_command(OUTPUT ${CMAKE_BINARY_DIR}/ui_assets.c
  COMMAND ${CMAKE_COMMAND} -DUI_DIR=${CMAKE_SOURCE_DIR}/ui -DOUT=${CMAKE_BINARY_DIR}/ui_assets.c
          -P ${CMAKE_SOURCE_DIR}/ui/embed.cmake
  DEPENDS ${FOAM_UI_FILES} ${CMAKE_SOURCE_DIR}/ui/embed.cmake VERBATIM)
file(GLOB FOAM_SERVER_SRC CONFIGURE_DEPENDS server/*.c)
list(FILTER FOAM_SERVER_SRC EXCLUDE REGEX "/main\\.c$")
add_library(foamserver STATIC ${FOAM_SERVER_SRC} ${CMAKE_BINARY_DIR}/openapi_yaml.c
            ${CMAKE_BINARY_DIR}/ui_assets.c)
target_include_directories(foamserver PUBLIC server)
target_link_libraries(foamserver PUBLIC foamcodec foamcore PkgConfig::MHD PkgConfig::JANSSON
                      PkgConfig::SQLITE PkgConfig::GNUTLS Threads::Threads)
add_executable(foamd server/main.c)
target_link_libraries(foamd PRIVATE foamserver)

# client: the CLI.
file(GLOB FOAM_CLIENT_SRC CONFIGURE_DEPENDS client/*.c)
if(FOAM_CLIENT_SRC)
  add_executable(foamctl ${FOAM_CLIENT_SRC})
  target_link_libraries(foamctl PRIVATE PkgConfig::CURL PkgConfig::JANSSON m)
endif()

enable_testing()

# mpi: foam-ensemble, ensembles under MPI (built only when MPI is found). It parses specs and
# renders results with the daemon's codec, so both give the same bytes.
find_package(MPI COMPONENTS C)
if(MPI_C_FOUND)
  add_executable(foam-ensemble mpi/foam-ensemble.c)
  target_link_libraries(foam-ensemble PRIVATE foamcodec MPI::MPI_C)
  add_test(NAME mpi/test_ranks COMMAND ${CMAKE_SOURCE_DIR}/tests/mpi/test_ranks.sh
    $<TARGET_FILE:foam-ensemble> ${MPIEXEC_EXECUTABLE})
  set_tests_properties(mpi/test_ranks PROPERTIES LABELS mpi TIMEOUT 600)
endif()
# The folders' layering: every #include between them points one way (tests/layout).
add_test(NAME layout/layers COMMAND ${CMAKE_SOURCE_DIR}/tests/layout/check_layers.sh ${CMAKE_SOURCE_DIR})
set_tests_properties(layout/layers PROPERTIES LABELS layout)
# The docs name only flags and commands the binaries have (tests/layout/check_docs.sh).
if(TARGET foamctl)
  add_test(NAME layout/docs COMMAND ${CMAKE_SOURCE_DIR}/tests/layout/check_docs.sh
    $<TARGET_FILE:foamd> $<TARGET_FILE:foamctl>)
  set_tests_properties(layout/docs PROPERTIES LABELS layout)
endif()
# Unit and statistics tests: one program per file, linked against the core.
file(GLOB FOAM_UNIT_TESTS CONFIGURE_DEPENDS tests/unit/test_*.c tests/stats/test_*.c)
foreach(src ${FOAM_UNIT_TESTS})
  get_filename_component(name ${src} NAME_WE)
  get_filename_component(dir ${src} DIRECTORY)
  get_filename_component(kind ${dir} NAME)
  add_executable(${name} ${src} tests/test.c) # test.c: the tally of test.h
  target_include_directories(${name} PRIVATE tests)
  target_link_libraries(${name} PRIVATE foamcore)
  target_compile_definitions(${name} PRIVATE FOAM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  add_test(NAME ${kind}/${name} COMMAND ${name})
  set_tests_properties(${kind}/${name} PROPERTIES LABELS ${kind} TIMEOUT 600)
endforeach()

target_link_libraries(test_kinetic_cancel PRIVATE Threads::Threads)
# foam_alloc_fail(TARGET): link the allocation-failure wrappers (tests/alloc_fail.h) into TARGET,
# every allocation of what it links going through them.
function(foam_alloc_fail target)
  target_sources(${target} PRIVATE ${CMAKE_SOURCE_DIR}/tests/alloc_fail.c)
  target_link_options(${target} PRIVATE
    "LINKER:--wrap=malloc,--wrap=calloc,--wrap=realloc,--wrap=aligned_alloc,--wrap=posix_memalign,--wrap=free")
endfunction()
# The allocation-failure test sees every allocation the core makes through the wrappers.
foam_alloc_fail(test_alloc_fail)

# API tests: real HTTP against a real daemon started on a free port.
set(FOAM_CONTRACT_LOG ${CMAKE_BINARY_DIR}/contract.log)
find_program(NODE_EXECUTABLE node)
if(NODE_EXECUTABLE AND EXISTS ${CMAKE_SOURCE_DIR}/node_modules/ajv/package.json)
  set(FOAM_CONTRACT ON)
else()
  set(FOAM_CONTRACT OFF)
  message(WARNING "node or node_modules missing (run npm ci): the contract test is left out")
endif()
file(GLOB FOAM_API_TESTS CONFIGURE_DEPENDS tests/api/test_*.c)
# zlib (Debian zlib1g-dev, scripts/install-test-deps) reads back the PNGs the plot tests render
pkg_check_modules(ZLIB QUIET IMPORTED_TARGET zlib)
foreach(src ${FOAM_API_TESTS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src} tests/api/daemon.c tests/api/svgcheck.c tests/spawn.c tests/test.c)
  target_include_directories(${name} PRIVATE tests tests/api)
  target_link_libraries(${name} PRIVATE PkgConfig::CURL PkgConfig::JANSSON Threads::Threads m)
  if(ZLIB_FOUND)
    target_link_libraries(${name} PRIVATE PkgConfig::ZLIB)
    target_compile_definitions(${name} PRIVATE FOAM_HAVE_ZLIB=1)
  endif()
  target_compile_definitions(${name} PRIVATE
    FOAMD_PATH="$<TARGET_FILE:foamd>"
    FOAMCTL_PATH="${CMAKE_BINARY_DIR}/foamctl"
    OPENAPI_PATH="${CMAKE_SOURCE_DIR}/api/openapi.yaml"
    FOAM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  add_dependencies(${name} foamd)
  if(TARGET foamctl)
    add_dependencies(${name} foamctl)
  endif()
  add_test(NAME api/${name} COMMAND ${name})
  set_tests_properties(api/${name} PROPERTIES LABELS api TIMEOUT 600
    ENVIRONMENT FOAMD_CONTRACT_LOG=${FOAM_CONTRACT_LOG}
    FIXTURES_REQUIRED contract_clean FIXTURES_SETUP contract_log)
endforeach()

# The contract test: the API tests above log every exchange (tests/api/daemon.c) and
# tests/contract/validate.js checks each against api/openapi.yaml. Needs node and `npm ci`.
if(FOAM_CONTRACT)
  add_test(NAME contract/clean COMMAND ${CMAKE_COMMAND} -E remove -f ${FOAM_CONTRACT_LOG})
  set_tests_properties(contract/clean PROPERTIES FIXTURES_SETUP contract_clean LABELS contract)
  # the models' own diagnostics field lists, compared with the description's schemas
  add_executable(diag_fields tests/contract/diag_fields.c)
  target_link_libraries(diag_fields PRIVATE foamcore)
  add_test(NAME contract/validate
    COMMAND ${NODE_EXECUTABLE} tests/contract/validate.js ${FOAM_CONTRACT_LOG} api/openapi.yaml
            $<TARGET_FILE:diag_fields>
    WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(contract/validate PROPERTIES FIXTURES_REQUIRED contract_log LABELS contract)
  # the per-model schemas of the description are those the model classes' option tables give
  # (GET /v1/models of a daemon the script starts; --write regenerates them)
  add_test(NAME contract/model_schemas
    COMMAND ${NODE_EXECUTABLE} tests/contract/model_schemas.js $<TARGET_FILE:foamd> api/openapi.yaml
    WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(contract/model_schemas PROPERTIES LABELS contract)
  # a typed client: TypeScript types generated from the description (openapi-typescript), a
  # strict client program (openapi-fetch) compiled with tsc and run against a real daemon, and
  # a file of wrong uses each of which must be a type error (tests/client-ts)
  add_test(NAME client-ts/tour
    COMMAND ${NODE_EXECUTABLE} tests/client-ts/run.js $<TARGET_FILE:foamd> ${CMAKE_BINARY_DIR}/client-ts
    WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(client-ts/tour PROPERTIES LABELS contract TIMEOUT 300)
endif()
# The daemon's ensemble results against foam-ensemble's, when it is built.
if(TARGET foam-ensemble AND TARGET test_ensembles)
  target_compile_definitions(test_ensembles PRIVATE
    FOAM_ENSEMBLE_PATH="$<TARGET_FILE:foam-ensemble>" MPIEXEC_PATH="${MPIEXEC_EXECUTABLE}")
  add_dependencies(test_ensembles foam-ensemble)
endif()
# cluster ensembles through mpirun as the daemon's launcher (a skip, 77, without MPI)
if(TARGET foam-ensemble AND TARGET test_cluster)
  target_compile_definitions(test_cluster PRIVATE
    FOAM_ENSEMBLE_PATH="$<TARGET_FILE:foam-ensemble>" MPIEXEC_PATH="${MPIEXEC_EXECUTABLE}")
  add_dependencies(test_cluster foam-ensemble)
endif()
if(TARGET test_cluster)
  set_tests_properties(api/test_cluster PROPERTIES LABELS "api;mpi" SKIP_RETURN_CODE 77)
  # the same through srun on a one-node Slurm cluster the test starts (a skip, 77, saying why)
  add_test(NAME api/test_cluster_slurm COMMAND test_cluster slurm)
  set_tests_properties(api/test_cluster_slurm PROPERTIES LABELS "api;mpi;slurm" TIMEOUT 600
    SKIP_RETURN_CODE 77 ENVIRONMENT FOAMD_CONTRACT_LOG=${FOAM_CONTRACT_LOG}
    FIXTURES_REQUIRED contract_clean FIXTURES_SETUP contract_log)
endif()
# the same, run as "test_ensembles mpi": a skip (77) when foam-ensemble is not built
if(TARGET test_ensembles)
  add_test(NAME api/test_ensembles_mpi COMMAND test_ensembles mpi)
  set_tests_properties(api/test_ensembles_mpi PROPERTIES LABELS "api;mpi" TIMEOUT 600
    SKIP_RETURN_CODE 77 ENVIRONMENT FOAMD_CONTRACT_LOG=${FOAM_CONTRACT_LOG}
    FIXTURES_REQUIRED contract_clean FIXTURES_SETUP contract_log)
endif()

# Benchmarks: programs that print figures (not run by ctest).
file(GLOB FOAM_BENCH CONFIGURE_DEPENDS tests/bench/bench_*.c)
foreach(src ${FOAM_BENCH})
  get_filename_component(name ${src} NAME_WE)
  # wire.c: the raw HTTP client some use; spawn.c: how those start their daemon
  add_executable(${name} ${src} tests/bench/wire.c tests/spawn.c)
  target_include_directories(${name} PRIVATE tests)
  target_link_libraries(${name} PRIVATE foamcore Threads::Threads)
endforeach()

# The program that wrote the import preset's example foam, tests/data/foam-photo.json.
add_executable(make_foam_photo tests/data/make_foam_photo.c)
target_link_libraries(make_foam_photo PRIVATE foamcore)

# The dashboard in a real browser (tests/ui): node, playwright-core (npm ci in tests/ui) and
# Debian's chromium. Exit 77 is a skip, with its reason printed; FOAM_REQUIRE_BROWSER=1 (CI)
# makes a missing browser a failure.
find_program(FOAM_NODE node)
if(FOAM_NODE)
  add_test(NAME ui/dashboard COMMAND ${FOAM_NODE} ${CMAKE_SOURCE_DIR}/tests/ui/dashboard.test.mjs)
else()
  add_test(NAME ui/dashboard COMMAND sh -c
    "echo 'SKIPPED: browser test not run: node is not installed (scripts/install-test-deps)'; [ \"$FOAM_REQUIRE_BROWSER\" = 1 ] && exit 1; exit 77")
endif()
set_tests_properties(ui/dashboard PROPERTIES LABELS ui TIMEOUT 1200 SKIP_RETURN_CODE 77
  ENVIRONMENT "FOAMD=$<TARGET_FILE:foamd>;ARTIFACTS=${CMAKE_BINARY_DIR}/ui-artifacts")

# The durability test reads and damages the store itself, and reseals checkpoints.
if(TARGET test_durable)
  # the store's row seals, to seal rows a test changes (the checks behind the seals)
  target_sources(test_durable PRIVATE server/seal.c codec/sha256.c)
  target_include_directories(test_durable PRIVATE server codec)
  target_link_libraries(test_durable PRIVATE foamcore PkgConfig::SQLITE)
endif()

# The allocation-failure sweep of the server's request paths: the server in process, every
# allocation of the server and the core through the wrappers.
add_executable(test_alloc_server tests/server/test_alloc_server.c tests/test.c)
target_include_directories(test_alloc_server PRIVATE tests)
target_link_libraries(test_alloc_server PRIVATE foamserver)
foam_alloc_fail(test_alloc_server)
add_test(NAME server/test_alloc_server COMMAND test_alloc_server)
set_tests_properties(server/test_alloc_server PROPERTIES LABELS server TIMEOUT 600)

# libFuzzer harnesses: one per file, linked with the server library (fuzz_http runs the whole
# server in process, the others call its JSON codec).
if(FOAM_FUZZ)
  file(GLOB FOAM_FUZZ_SRC CONFIGURE_DEPENDS tests/fuzz/fuzz_*.c)
  foreach(src ${FOAM_FUZZ_SRC})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE foamserver)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()

# Installing (cmake --install; the Debian package uses it): the programs, their manual pages
# generated at build time from the programs' own tables (foamd's settings, foamctl's commands)
# so they cannot drift, the service unit, a commented configuration (its defaults generated
# the same way), and bash completion for foamctl.
include(GNUInstallDirs)
set(FOAM_SYSTEMD_UNIT_DIR "lib/systemd/system" CACHE STRING
  "where the service unit is installed, relative to the prefix")
set(FOAM_GEN ${CMAKE_BINARY_DIR}/dist)
add_custom_command(OUTPUT ${FOAM_GEN}/foamd.1
  COMMAND ${CMAKE_COMMAND} -DPROG=$<TARGET_FILE:foamd> -DARG=--help-man -DOUT=${FOAM_GEN}/foamd.1
          -P ${CMAKE_SOURCE_DIR}/cmake/run-to-file.cmake
  DEPENDS foamd ${CMAKE_SOURCE_DIR}/cmake/run-to-file.cmake VERBATIM)
add_custom_command(OUTPUT ${FOAM_GEN}/foamctl.1
  COMMAND ${CMAKE_COMMAND} -DPROG=$<TARGET_FILE:foamctl> -DARG=--help-man
          -DOUT=${FOAM_GEN}/foamctl.1 -P ${CMAKE_SOURCE_DIR}/cmake/run-to-file.cmake
  DEPENDS foamctl ${CMAKE_SOURCE_DIR}/cmake/run-to-file.cmake VERBATIM)
add_custom_command(OUTPUT ${FOAM_GEN}/foamd.conf
  COMMAND ${CMAKE_COMMAND} -DPROG=$<TARGET_FILE:foamd> -DARG=--help-conf
          -DHEAD=${CMAKE_SOURCE_DIR}/dist/foamd.conf.head -DOUT=${FOAM_GEN}/foamd.conf
          -P ${CMAKE_SOURCE_DIR}/cmake/run-to-file.cmake
  DEPENDS foamd ${CMAKE_SOURCE_DIR}/dist/foamd.conf.head ${CMAKE_SOURCE_DIR}/cmake/run-to-file.cmake
  VERBATIM)
add_custom_target(dist_files ALL DEPENDS ${FOAM_GEN}/foamd.1 ${FOAM_GEN}/foamctl.1
  ${FOAM_GEN}/foamd.conf)
configure_file(dist/foamd.service.in ${FOAM_GEN}/foamd.service @ONLY)
install(TARGETS foamd foamctl RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
if(TARGET foam-ensemble)
  install(TARGETS foam-ensemble RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
install(FILES ${FOAM_GEN}/foamd.1 ${FOAM_GEN}/foamctl.1 DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
install(FILES ${FOAM_GEN}/foamd.service DESTINATION ${FOAM_SYSTEMD_UNIT_DIR})
install(FILES ${FOAM_GEN}/foamd.conf DESTINATION ${CMAKE_INSTALL_SYSCONFDIR}/foamd)
install(FILES dist/foamctl.bash DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions
  RENAME foamctl)
# The install tree: every file in place, the manual pages naming every flag of --help, the
# unit's ExecStart running the installed foamd on the installed configuration, and
# systemd-analyze verify of the unit (skipped, 77, without systemd).
add_test(NAME install/tree COMMAND ${CMAKE_SOURCE_DIR}/tests/install/test_install.sh
  ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR})
set_tests_properties(install/tree PROPERTIES LABELS install TIMEOUT 300 SKIP_RETURN_CODE 77)
