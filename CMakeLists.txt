# foamd: a simulation server for two-dimensional foams coarsening by edge rupture.
cmake_minimum_required(VERSION 3.16)
project(foamd VERSION 0.1.0 LANGUAGES C)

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
if(FOAM_SANITIZE)
  add_compile_options(-fsanitize=${FOAM_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${FOAM_SANITIZE})
endif()

find_package(PkgConfig REQUIRED)
pkg_check_modules(MHD REQUIRED IMPORTED_TARGET libmicrohttpd)
pkg_check_modules(JANSSON REQUIRED IMPORTED_TARGET jansson)
pkg_check_modules(GSL REQUIRED IMPORTED_TARGET gsl)
pkg_check_modules(CURL REQUIRED IMPORTED_TARGET libcurl)
find_package(Threads REQUIRED)

# core: the models; no HTTP, no JSON.
file(GLOB FOAM_CORE_SRC CONFIGURE_DEPENDS core/*.c core/network/*.c)
add_library(foamcore STATIC ${FOAM_CORE_SRC})
target_include_directories(foamcore PUBLIC core core/network)
target_link_libraries(foamcore PUBLIC PkgConfig::GSL m)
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

# server: the daemon.
file(GLOB FOAM_SERVER_SRC CONFIGURE_DEPENDS server/*.c)
if(FOAM_SERVER_SRC)
  add_executable(foamd ${FOAM_SERVER_SRC})
  target_link_libraries(foamd PRIVATE foamcore PkgConfig::MHD PkgConfig::JANSSON Threads::Threads)
endif()

# client: the CLI.
file(GLOB FOAM_CLIENT_SRC CONFIGURE_DEPENDS client/*.c)
if(FOAM_CLIENT_SRC)
  add_executable(foamctl ${FOAM_CLIENT_SRC})
  target_link_libraries(foamctl PRIVATE PkgConfig::CURL PkgConfig::JANSSON m)
endif()

enable_testing()
# Unit and statistics tests: one program per file, linked against the core.
file(GLOB FOAM_UNIT_TESTS CONFIGURE_DEPENDS tests/unit/test_*.c tests/stats/test_*.c)
foreach(src ${FOAM_UNIT_TESTS})
  get_filename_component(name ${src} NAME_WE)
  get_filename_component(dir ${src} DIRECTORY)
  get_filename_component(kind ${dir} NAME)
  add_executable(${name} ${src})
  target_include_directories(${name} PRIVATE tests)
  target_link_libraries(${name} PRIVATE foamcore)
  add_test(NAME ${kind}/${name} COMMAND ${name})
  set_tests_properties(${kind}/${name} PROPERTIES LABELS ${kind} TIMEOUT 600)
endforeach()

target_link_libraries(test_kinetic_cancel PRIVATE Threads::Threads)
# The allocation-failure test sees every allocation the core makes through wrappers.
target_link_options(test_alloc_fail PRIVATE
  "LINKER:--wrap=malloc,--wrap=calloc,--wrap=realloc,--wrap=aligned_alloc,--wrap=posix_memalign,--wrap=free")

# API tests: real HTTP against a real daemon started on a free port.
file(GLOB FOAM_API_TESTS CONFIGURE_DEPENDS tests/api/test_*.c)
foreach(src ${FOAM_API_TESTS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src} tests/api/daemon.c)
  target_include_directories(${name} PRIVATE tests tests/api)
  target_link_libraries(${name} PRIVATE PkgConfig::CURL PkgConfig::JANSSON Threads::Threads)
  target_compile_definitions(${name} PRIVATE
    FOAMD_PATH="$<TARGET_FILE:foamd>"
    FOAMCTL_PATH="${CMAKE_BINARY_DIR}/foamctl"
    OPENAPI_PATH="${CMAKE_SOURCE_DIR}/api/openapi.yaml")
  add_dependencies(${name} foamd)
  if(TARGET foamctl)
    add_dependencies(${name} foamctl)
  endif()
  add_test(NAME api/${name} COMMAND ${name})
  set_tests_properties(api/${name} PROPERTIES LABELS api TIMEOUT 600)
endforeach()

# Benchmarks: programs that print figures (not run by ctest).
file(GLOB FOAM_BENCH CONFIGURE_DEPENDS tests/bench/bench_*.c)
foreach(src ${FOAM_BENCH})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_include_directories(${name} PRIVATE tests)
  target_link_libraries(${name} PRIVATE foamcore Threads::Threads)
endforeach()
