cmake_minimum_required(VERSION 3.16)
project(bench_msgs NONE)
enable_language(C CXX)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(action_msgs REQUIRED)
find_package(unique_identifier_msgs REQUIRED)

# The dependency wheels were built elsewhere: their exported Python typesupport targets name the build
# host's interpreter include directories. Point them at this interpreter's headers and numpy's.
find_package(Python3 REQUIRED COMPONENTS Interpreter Development NumPy)
foreach(dep builtin_interfaces action_msgs unique_identifier_msgs service_msgs)
  if(TARGET ${dep}::${dep}__rosidl_generator_py)
    set_target_properties(${dep}::${dep}__rosidl_generator_py PROPERTIES
      INTERFACE_INCLUDE_DIRECTORIES "${Python3_INCLUDE_DIRS};${Python3_NumPy_INCLUDE_DIRS}")
  endif()
endforeach()

file(GLOB _msgs RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} CONFIGURE_DEPENDS msg/*.msg)
file(GLOB _srvs RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} CONFIGURE_DEPENDS srv/*.srv)
file(GLOB _actions RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} CONFIGURE_DEPENDS action/*.action)
list(SORT _msgs)
list(SORT _srvs)
list(SORT _actions)

rosidl_generate_interfaces(${PROJECT_NAME}
  ${_msgs} ${_srvs} ${_actions}
  DEPENDENCIES builtin_interfaces action_msgs unique_identifier_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
