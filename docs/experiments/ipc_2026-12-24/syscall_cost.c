#include <fcntl.h>
#include <stdio.h>
#include <time.h>
#include <sys/socket.h>
int main(){int sv[2];socketpair(AF_UNIX,SOCK_DGRAM,0,sv);struct timespec a,b;int n=1000000;
clock_gettime(CLOCK_MONOTONIC,&a);for(int i=0;i<n;i++)fcntl(sv[0],F_GETFD);clock_gettime(CLOCK_MONOTONIC,&b);
printf("fcntl F_GETFD %.3f us\n",((b.tv_sec-a.tv_sec)*1e9+(b.tv_nsec-a.tv_nsec))/n/1e3);
char c=0;char buf[32];clock_gettime(CLOCK_MONOTONIC,&a);for(int i=0;i<n;i++){send(sv[1],&c,1,0);recv(sv[0],buf,32,0);}clock_gettime(CLOCK_MONOTONIC,&b);
printf("send+recv 1B %.3f us\n",((b.tv_sec-a.tv_sec)*1e9+(b.tv_nsec-a.tv_nsec))/n/1e3);}
