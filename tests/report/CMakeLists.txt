gtos_test(report_test SOURCES report_test.cc LIBS gtos_report gtos_stats gtos_io)
