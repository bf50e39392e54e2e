"""pytest imports this file first and puts ``tests/`` on ``sys.path``, so that the test
folders share ``toy_models`` (small known HMMs)."""
