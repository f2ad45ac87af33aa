springtune_add_test(server_store_test SOURCES job_store_test.cpp LIBS springtune::server_store)
