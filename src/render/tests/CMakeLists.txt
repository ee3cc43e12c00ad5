arfluid_add_test(NAME render_projection_test SOURCES projection_test.cpp LIBS arfluid_render LABELS render TIMEOUT 60)
arfluid_add_test(NAME render_renderer_test SOURCES renderer_test.cpp LIBS arfluid_render LABELS render TIMEOUT 180)
arfluid_add_test(NAME render_soak_test SOURCES soak_test.cpp LIBS arfluid_render LABELS render TIMEOUT 180)
arfluid_add_test(NAME render_reference_test SOURCES reference_test.cpp LIBS arfluid_render LABELS render TIMEOUT 120)
