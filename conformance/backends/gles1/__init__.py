"""conformance.backends.gles1"""
