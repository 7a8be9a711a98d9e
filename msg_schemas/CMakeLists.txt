cmake_minimum_required(VERSION 3.20)
project(psp_ros_msgs C CXX)

if(NOT CMAKE_C_STANDARD)
  set(CMAKE_C_STANDARD 99)
endif()
if(NOT CMAKE_CXX_STANDARD)
  set(CMAKE_CXX_STANDARD 17)
endif()
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

# Installed layout: libraries in <prefix>/lib, Python extensions in
# <prefix>/lib/pythonX.Y/site-packages/psp_ros_msgs. Both get an RPATH to
# <prefix>/lib so the typesupport libraries load at import time. It is written as
# DT_RPATH (not RUNPATH) because the wheels' own libraries carry no RPATH and
# DT_RPATH also applies to their dependencies, so the import does not depend on
# the LD_LIBRARY_PATH that the wheels' bootstrap sets up.
set(CMAKE_INSTALL_RPATH "$ORIGIN;$ORIGIN/../../..")
add_link_options("LINKER:--disable-new-dtags")

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(std_msgs REQUIRED)
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module NumPy)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/BallState.msg"
  "msg/PlayerState.msg"
  "msg/WorldState.msg"
  "msg/PlayerCommand.msg"
  "msg/TeamCommand.msg"
  "msg/PlanStatus.msg"
  "srv/History.srv"
  DEPENDENCIES builtin_interfaces std_msgs
)

# The message wheels' exported targets carry the Python and NumPy include
# directories of the machine they were built on (/opt/python/...), which do not
# exist here and make CMake refuse to generate. Keep the entries that exist and
# add this interpreter's.
get_property(_imported_targets DIRECTORY PROPERTY IMPORTED_TARGETS)
foreach(_target IN LISTS _imported_targets)
  get_target_property(_dirs ${_target} INTERFACE_INCLUDE_DIRECTORIES)
  if(NOT _dirs)
    continue()
  endif()
  set(_kept "")
  set(_dropped FALSE)
  foreach(_dir IN LISTS _dirs)
    if(_dir MATCHES "^\\$<" OR EXISTS "${_dir}")
      list(APPEND _kept "${_dir}")
    else()
      set(_dropped TRUE)
    endif()
  endforeach()
  if(_dropped)
    list(APPEND _kept ${Python3_INCLUDE_DIRS} ${Python3_NumPy_INCLUDE_DIRS})
    list(REMOVE_DUPLICATES _kept)
    set_target_properties(${_target} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_kept}")
  endif()
endforeach()

ament_export_dependencies(rosidl_default_runtime)
ament_package()
