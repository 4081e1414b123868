# mbfuse_add_library(name sources...): target mbfuse_<name>, alias mbfuse::<name>, installed and exported.
function(mbfuse_add_library name)
  add_library(mbfuse_${name} ${ARGN})
  add_library(mbfuse::${name} ALIAS mbfuse_${name})
  set_target_properties(mbfuse_${name} PROPERTIES EXPORT_NAME ${name} POSITION_INDEPENDENT_CODE ON)
  target_compile_features(mbfuse_${name} PUBLIC cxx_std_17)
  target_include_directories(mbfuse_${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  mbfuse_set_warnings(mbfuse_${name})
  target_compile_definitions(mbfuse_${name} PRIVATE $<$<CONFIG:Debug>:EIGEN_INITIALIZE_MATRICES_BY_NAN>)
  install(TARGETS mbfuse_${name} EXPORT mbfuseTargets)
  install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()

function(mbfuse_set_warnings target)
  target_compile_options(${target} PRIVATE
    "$<$<CXX_COMPILER_ID:GNU,Clang,AppleClang>:-Wall;-Wextra;-Wpedantic;-Wshadow>"
    "$<$<AND:$<BOOL:${MBFUSE_WERROR}>,$<CXX_COMPILER_ID:GNU,Clang,AppleClang>>:-Werror>")
endfunction()
