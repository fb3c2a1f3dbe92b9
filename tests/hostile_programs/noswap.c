/* noswap: single-buffered, draws one lit triangle in main, glFlush, and exits without a glutSwapBuffers: its
 * trace has no frame end (glXSwapBuffers). litmus trace judges the draw as one frame with no pixels, and says
 * in one line that there is no frame. */
#include <GL/freeglut.h>

int main(int argc, char **argv)
{
    glutInit(&argc, argv);
    glutInitDisplayMode(GLUT_SINGLE | GLUT_RGB);
    glutInitWindowSize(64, 64);
    glutCreateWindow("noswap");
    glEnable(GL_LIGHTING);
    glEnable(GL_LIGHT0);
    glClear(GL_COLOR_BUFFER_BIT);
    glBegin(GL_TRIANGLES);
    glNormal3f(0.0f, 0.0f, 1.0f);
    glVertex3f(-0.5f, -0.5f, 0.0f);
    glVertex3f(0.5f, -0.5f, 0.0f);
    glVertex3f(0.0f, 0.5f, 0.0f);
    glEnd();
    glFlush();
    return 0;
}
