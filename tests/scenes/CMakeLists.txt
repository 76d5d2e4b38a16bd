# tests for scenes
