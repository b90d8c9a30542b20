"""frictionlib.book.ch04_v1_design"""
