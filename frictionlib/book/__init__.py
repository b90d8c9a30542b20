"""frictionlib.book"""
