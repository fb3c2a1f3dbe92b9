"""conformance.verdict"""
