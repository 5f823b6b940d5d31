//! A client of the qi messaging protocol that NAOqi speaks (issue 9).
