# attentiond executable (daemon work)
