# milepost_evaluation
