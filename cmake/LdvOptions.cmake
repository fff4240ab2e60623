# Warning and sanitizer flags shared by every project target (not by third-party code).
add_library(ldv_options INTERFACE)
target_compile_options(ldv_options INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
                                             -Wno-missing-field-initializers)
if(LDV_WERROR)
  target_compile_options(ldv_options INTERFACE -Werror)
endif()
# Under ASan, Eigen stops trusting malloc's 16-byte alignment and allocates by hand (pointer
# offset kept before the block), while Ceres, built without ASan, uses plain malloc: a matrix
# allocated on one side and freed on the other is a heap-buffer-overflow or a bad free (the
# extrinsics gradient checks and the wizard's covariance under scripts/test-sanitizers asan).
# ASan's malloc is 16-byte aligned on 64-bit Linux like glibc's, so both sides may agree on that.
set(LDV_EIGEN_UNDER_ASAN EIGEN_MALLOC_ALREADY_ALIGNED=1)
if(LDV_ASAN)
  target_compile_options(ldv_options INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                                               -fno-sanitize-recover=undefined)
  target_link_options(ldv_options INTERFACE -fsanitize=address,undefined)
  target_compile_definitions(ldv_options INTERFACE ${LDV_EIGEN_UNDER_ASAN})
endif()
if(LDV_FUZZ)
  # Coverage for libFuzzer in every project library; the fuzz executables add -fsanitize=fuzzer.
  target_compile_options(ldv_options INTERFACE -fsanitize=fuzzer-no-link,address,undefined
                                               -fno-omit-frame-pointer)
  target_link_options(ldv_options INTERFACE -fsanitize=address,undefined)
  target_compile_definitions(ldv_options INTERFACE ${LDV_EIGEN_UNDER_ASAN})
endif()
if(LDV_TSAN)
  target_compile_options(ldv_options INTERFACE -fsanitize=thread -fno-omit-frame-pointer)
  target_link_options(ldv_options INTERFACE -fsanitize=thread)
endif()

# ldv_add_library(NAME DIR DEPS...): a layer library from DIR/src/*.cpp with public DIR/include.
function(ldv_add_library name)
  cmake_parse_arguments(ARG "" "" "PUBLIC;PRIVATE" ${ARGN})
  file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
  if(NOT srcs)
    # Headers only (so far): an interface library keeps the tree configurable.
    add_library(${name} INTERFACE)
    target_include_directories(${name} INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
    target_link_libraries(${name} INTERFACE ${ARG_PUBLIC})
    return()
  endif()
  add_library(${name} STATIC ${srcs})
  target_include_directories(${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                     PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(${name} PUBLIC ${ARG_PUBLIC} PRIVATE ldv_options ${ARG_PRIVATE})
endfunction()

# ldv_add_test_suite(NAME DIR LIBS...): one gtest executable per library from tests/DIR/*.cpp.
function(ldv_add_test_suite name)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  if(NOT srcs)
    return()
  endif()
  add_executable(${name} ${srcs})
  target_link_libraries(${name} PRIVATE ldv_options ${ARG_LIBS} GTest::gtest GTest::gtest_main GTest::gmock)
  target_compile_definitions(${name} PRIVATE LDV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "LDV_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endfunction()
