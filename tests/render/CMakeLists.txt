# tests for render
