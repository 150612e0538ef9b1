# tests of milepost_evaluation
