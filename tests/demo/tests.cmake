dmpfield_add_test(demo tests/demo/test_demo.cpp LIBS dmpfield)
