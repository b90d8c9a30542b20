"""frictionlib.book.ch02_friction_models"""
