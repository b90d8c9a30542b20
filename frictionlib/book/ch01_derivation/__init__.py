"""frictionlib.book.ch01_derivation"""
