"""Searching for the best shift schedule: grid, genetic (NSGA-II) and a dynamic-programming bound."""
