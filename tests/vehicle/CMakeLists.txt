# tests for vehicle
