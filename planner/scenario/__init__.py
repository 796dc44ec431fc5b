"""Scenario files: loading and validation, their schema and bounds, place regions, object
descriptions, and the random-task generator."""
