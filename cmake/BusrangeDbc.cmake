# busrange_generate_dbc: C++17 code from a DBC file at build time (tools/dbcgen).
#
#   busrange_generate_dbc(TARGET <lib> DBC <file.dbc> NAMESPACE <ns>
#                         [PHYS_TYPE float|double] [FILL_BYTE <0x00|0xFF>] [LENIENT])
#
# Makes the static library <lib> from ${PROJECT_BINARY_DIR}/generated/dbc/<lib>.{hpp,cpp}
# (include as "dbc/<lib>.hpp"; "dbc/<lib>_reflect.hpp" is the host-test reflection header):
# per message its struct, encode/decode and the raw level; per receiving node of BU_ its
# dispatcher dispatch_to_<node> calling handler.on_<Message> (docs/can.md "Generated C++").
# The code is regenerated when the DBC or the generator changes; what it looks like is
# reviewed in tests/unit/tools/dbcgen/snapshot/ (ctest dbcgen_snapshot). The library links
# busrange_common (include root) and, privately, busrange_core_flags (warnings as errors).
find_package(Python3 REQUIRED COMPONENTS Interpreter)

set(BUSRANGE_DBCGEN_DIR ${CMAKE_CURRENT_LIST_DIR}/../tools/dbcgen)

function(busrange_generate_dbc)
  cmake_parse_arguments(ARG "LENIENT" "TARGET;DBC;NAMESPACE;PHYS_TYPE;FILL_BYTE" "" ${ARGN})
  foreach(required TARGET DBC NAMESPACE)
    if(NOT ARG_${required})
      message(FATAL_ERROR "busrange_generate_dbc: ${required} is required")
    endif()
  endforeach()
  if(NOT ARG_PHYS_TYPE)
    set(ARG_PHYS_TYPE float)
  endif()
  if(NOT ARG_FILL_BYTE)
    set(ARG_FILL_BYTE 0x00)
  endif()
  get_filename_component(dbc ${ARG_DBC} ABSOLUTE)
  set(out_dir ${PROJECT_BINARY_DIR}/generated/dbc)
  set(outputs ${out_dir}/${ARG_TARGET}.hpp ${out_dir}/${ARG_TARGET}.cpp
              ${out_dir}/${ARG_TARGET}_reflect.hpp)
  set(options)
  if(ARG_LENIENT)
    list(APPEND options --lenient)
  endif()
  add_custom_command(
    OUTPUT ${outputs}
    COMMAND Python3::Interpreter ${BUSRANGE_DBCGEN_DIR}/dbcgen.py ${dbc}
            --out-dir ${out_dir} --name ${ARG_TARGET} --namespace ${ARG_NAMESPACE}
            --include-prefix dbc/ --phys-type ${ARG_PHYS_TYPE} --fill-byte ${ARG_FILL_BYTE}
            ${options}
    DEPENDS ${dbc} ${BUSRANGE_DBCGEN_DIR}/dbcgen.py ${BUSRANGE_DBCGEN_DIR}/dbc_parser.py
    COMMENT "dbcgen: ${ARG_DBC} -> ${ARG_TARGET}"
    VERBATIM)
  add_library(${ARG_TARGET} STATIC ${out_dir}/${ARG_TARGET}.cpp)
  target_sources(${ARG_TARGET} PRIVATE ${out_dir}/${ARG_TARGET}.hpp
                                       ${out_dir}/${ARG_TARGET}_reflect.hpp)
  target_include_directories(${ARG_TARGET} PUBLIC ${PROJECT_BINARY_DIR}/generated)
  # The core flags (-fno-exceptions, warnings as errors) are PRIVATE, as for every core
  # library, so host tests with exceptions can still include the headers.
  target_link_libraries(${ARG_TARGET} PUBLIC busrange_common PRIVATE busrange_core_flags)
endfunction()
