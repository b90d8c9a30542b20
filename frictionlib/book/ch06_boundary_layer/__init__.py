"""frictionlib.book.ch06_boundary_layer"""
