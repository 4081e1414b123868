# mbfuse_add_library(name sources...): target mbfuse_<name>, alias mbfuse::<name>, installed and
# exported in the package component MBFUSE_COMPONENT names (set by the folder: estimator,
# evaluation or frontends), so that a user can ask for a component without the others' SDKs.
function(mbfuse_add_library name)
  if(NOT MBFUSE_COMPONENT)
    message(FATAL_ERROR "mbfuse_add_library(${name}): MBFUSE_COMPONENT is not set in this folder")
  endif()
  add_library(mbfuse_${name} ${ARGN})
  add_library(mbfuse::${name} ALIAS mbfuse_${name})
  set_target_properties(mbfuse_${name} PROPERTIES EXPORT_NAME ${name} POSITION_INDEPENDENT_CODE ON)
  target_compile_features(mbfuse_${name} PUBLIC cxx_std_17)
  target_include_directories(mbfuse_${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  mbfuse_set_warnings(mbfuse_${name})
  target_compile_definitions(mbfuse_${name} PRIVATE $<$<CONFIG:Debug>:EIGEN_INITIALIZE_MATRICES_BY_NAN>)
  install(TARGETS mbfuse_${name} EXPORT mbfuse_${MBFUSE_COMPONENT}Targets)
  set_property(GLOBAL APPEND PROPERTY MBFUSE_COMPONENTS ${MBFUSE_COMPONENT})
  install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()

function(mbfuse_set_warnings target)
  target_compile_options(${target} PRIVATE
    "$<$<CXX_COMPILER_ID:GNU,Clang,AppleClang>:-Wall;-Wextra;-Wpedantic;-Wshadow>"
    "$<$<AND:$<BOOL:${MBFUSE_WERROR}>,$<CXX_COMPILER_ID:GNU,Clang,AppleClang>>:-Werror>")
endfunction()

# mbfuse_enable_sanitizers("address,undefined"): instruments everything built from here on and makes
# any undefined behaviour fatal, so a test that hits it fails instead of printing and passing.
function(mbfuse_enable_sanitizers sanitizers)
  if(NOT sanitizers)
    return()
  endif()
  add_compile_options(-fsanitize=${sanitizers} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${sanitizers})
  # With __SANITIZE_ADDRESS__ defined, Eigen stops trusting glibc's 16-byte aligned malloc and
  # switches to its own offset-allocating scheme; matrices that the uninstrumented libceres
  # allocated with plain malloc are then freed by that scheme (a bad free). glibc's malloc is
  # aligned, so telling Eigen so keeps one allocator on both sides.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endfunction()
