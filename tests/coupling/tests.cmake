# Potential-field coupling terms (report chapter 3).
dmpfield_add_test(obstacle_field tests/coupling/obstacle_field_test.cpp LIBS dmpfield)
