# A project outside catra that uses an installed catra (tests/install/):
# find_package(catra) with the planner alone and with the engine.
cmake_minimum_required(VERSION 3.25)
project(catra_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(catra REQUIRED COMPONENTS planner engine)
add_executable(quest_consumer quest_consumer.cpp)
target_link_libraries(quest_consumer PRIVATE catra::planner)
add_executable(engine_consumer engine_consumer.cpp)
target_link_libraries(engine_consumer PRIVATE catra::engine_core catra::observers)
