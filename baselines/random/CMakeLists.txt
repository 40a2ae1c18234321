# Uniform random actions (registered as `random`): the loop's smoke test before any learner.
acerac_add_agent(NAME random SOURCES random_agent.cpp TESTS tests/test_random.cpp)
