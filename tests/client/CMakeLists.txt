# client: the pure parts of the client library and the CLI (URL, SSE framing, error documents,
# progress lines, arguments), then the library and the daemon commands over loopback against a
# tiny Beast server in the test (test_server.hpp). The real daemon's tests live elsewhere.
springtune_add_test(client_unit_test
  SOURCES base_url_test.cpp sse_test.cpp client_error_test.cpp progress_display_test.cpp
          remote_args_test.cpp
  LIBS springtune::client springtune_cli)

springtune_add_test(client_loopback_test
  SOURCES test_server.cpp client_calls_test.cpp client_connection_test.cpp cli_remote_test.cpp
  LIBS springtune::client springtune_cli Boost::headers Threads::Threads)
