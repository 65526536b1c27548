gtos_test(stats_test SOURCES ttest_test.cc LIBS gtos_stats)
