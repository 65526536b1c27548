# The task runtime every role shares (no transport, no concrete kind): jobs and assets, the
# task-kind registry, the in-process executor.
add_library(gtos_jobs STATIC job.cc runtime.cc)
target_link_libraries(gtos_jobs PUBLIC gtos_core Threads::Threads PRIVATE gtos_io gtos_options)
