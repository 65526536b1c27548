# The task kinds each role registers (common/tasks/register.h): one binary per role, each linking
# only that role's kinds.
gtos_test(worker_kinds_test SOURCES role_kinds_test.cc LIBS gtos_tasks_worker)
target_compile_definitions(worker_kinds_test PRIVATE GTOS_TEST_ROLE="worker")
gtos_test(trainer_kinds_test SOURCES role_kinds_test.cc LIBS gtos_tasks_trainer)
target_compile_definitions(trainer_kinds_test PRIVATE GTOS_TEST_ROLE="trainer")
