# The DDS layer (docs/layout.md#the-rules: a separate library): RAII over Cyclone's C API, the C++
# form of the idl/ messages, and every topic's QoS in one place (qos.cc).
add_library(gtos_dds STATIC dds.cc messages.cc model_topic.cc qos.cc)
target_include_directories(gtos_dds PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(gtos_dds PUBLIC gtos_idl gtos_core CycloneDDS::ddsc PRIVATE gtos_io PRIVATE gtos_options)
target_compile_definitions(gtos_dds PRIVATE GTOS_SOFTWARE_VERSION="${GTOS_SOFTWARE_VERSION}")
# The serving half of the job protocol (gtos-worker, gtos-trainer --watch): jobs, assets and
# tasks from the bus, results back; it knows only the task registry, no concrete kind.
add_library(gtos_task_server STATIC task_server.cc)
target_link_libraries(gtos_task_server PUBLIC gtos_dds gtos_jobs PRIVATE gtos_io gtos_options)
