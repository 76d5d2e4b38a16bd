# tests for slam
