<?xml version="1.0"?>
<package format="2"><name>mypkg</name><version>0.0.1</version><description>baornn test fixture</description><maintainer email="none@example.com">none</maintainer><license>MIT</license></package>
