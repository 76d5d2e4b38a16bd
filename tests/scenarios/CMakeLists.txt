# tests for scenarios
