# GLSL shaders of the renderer (src/render), compiled to SPIR-V by glslc at
# build time into ${ARFLUID_SHADER_BINARY_DIR}. The renderer loads them from
# there (or from $ARFLUID_SHADER_DIR) at start-up and names any missing file.
set(ARFLUID_SHADER_BINARY_DIR "${CMAKE_BINARY_DIR}/shaders" CACHE INTERNAL "Compiled SPIR-V shaders")
if(TARGET Vulkan::glslc)
  set(_glslc $<TARGET_FILE:Vulkan::glslc>)
else()
  set(_glslc ${Vulkan_GLSLC_EXECUTABLE})
endif()

set(_sources
  surface.vert lit.frag water.vert water.frag
  flat.vert flat.frag
  overlay.vert overlay.frag
)
set(_outputs)
foreach(src ${_sources})
  set(out "${ARFLUID_SHADER_BINARY_DIR}/${src}.spv")
  add_custom_command(
    OUTPUT "${out}"
    COMMAND ${CMAKE_COMMAND} -E make_directory "${ARFLUID_SHADER_BINARY_DIR}"
    COMMAND ${_glslc} --target-env=vulkan1.2 -O -Werror
            -I "${CMAKE_CURRENT_SOURCE_DIR}" -MD -MF "${out}.d"
            -o "${out}" "${CMAKE_CURRENT_SOURCE_DIR}/${src}"
    DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${src}" "${CMAKE_CURRENT_SOURCE_DIR}/common.glsl"
    DEPFILE "${out}.d"
    COMMENT "glslc ${src}"
    VERBATIM)
  list(APPEND _outputs "${out}")
endforeach()
add_custom_target(arfluid_shaders ALL DEPENDS ${_outputs})
