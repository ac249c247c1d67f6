capsim_add_test(test_protocol_transport SOURCES test_transport.cpp LIBS capsim::protocol LABELS unit)
capsim_add_test(test_protocol_convert SOURCES test_convert.cpp LIBS capsim::protocol LABELS unit)
capsim_add_test(test_protocol_frames SOURCES test_frames.cpp LIBS capsim::protocol LABELS unit)
