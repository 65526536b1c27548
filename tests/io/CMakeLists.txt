gtos_test(io_test SOURCES sha256_test.cc atomic_file_test.cc npy_test.cc safe_path_test.cc json_file_test.cc LIBS gtos_io)
