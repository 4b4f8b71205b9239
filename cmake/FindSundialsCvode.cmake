# Locate SUNDIALS CVODE 6.x (Debian libsundials-dev) and define SUNDIALS::cvode_dense,
# an interface target with CVODE, the serial N_Vector, the dense matrix and dense solver.
find_path(SUNDIALS_INCLUDE_DIR cvode/cvode.h REQUIRED)
foreach(lib cvode nvecserial sunmatrixdense sunlinsoldense)
  find_library(SUNDIALS_${lib}_LIBRARY NAMES sundials_${lib} REQUIRED)
  list(APPEND SUNDIALS_CVODE_LIBRARIES ${SUNDIALS_${lib}_LIBRARY})
endforeach()
file(STRINGS "${SUNDIALS_INCLUDE_DIR}/sundials/sundials_config.h" _sun_ver
     REGEX "#define SUNDIALS_VERSION \"")
string(REGEX MATCH "[0-9]+\\.[0-9]+\\.[0-9]+" SUNDIALS_VERSION "${_sun_ver}")
if(SUNDIALS_VERSION VERSION_LESS 6.0 OR NOT SUNDIALS_VERSION VERSION_LESS 7.0)
  message(FATAL_ERROR "roasweep needs SUNDIALS 6.x (found '${SUNDIALS_VERSION}')")
endif()
message(STATUS "SUNDIALS ${SUNDIALS_VERSION}: ${SUNDIALS_CVODE_LIBRARIES}")
add_library(SUNDIALS::cvode_dense INTERFACE IMPORTED)
target_include_directories(SUNDIALS::cvode_dense INTERFACE ${SUNDIALS_INCLUDE_DIR})
target_link_libraries(SUNDIALS::cvode_dense INTERFACE ${SUNDIALS_CVODE_LIBRARIES})
