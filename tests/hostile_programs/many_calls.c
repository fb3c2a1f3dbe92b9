/* many_calls: about 10^5 GL calls over four frames: each frame a lit sphere of 10 triangle strips of 1250
 * vertices (a glNormal3f and a glVertex3f each), the light turned between frames, the material changed between
 * strips. The scale test of litmus trace (tests/test_reliability_trace_fuzz.py, docs/traces.md). */
#include <GL/freeglut.h>
#include <math.h>

#define FRAMES 4
#define STACKS 10
#define SLICES 624 /* 2 * (SLICES + 1) = 1250 vertices a strip */
#define PI 3.14159265f

static void display_frame(int frame)
{
    const GLfloat light[] = {cosf(0.5f * frame), 0.5f, sinf(0.5f * frame) + 1.0f, 0.0f};
    glClear(GL_COLOR_BUFFER_BIT);
    glLightfv(GL_LIGHT0, GL_POSITION, light);
    for (int i = 0; i < STACKS; ++i) {
        const GLfloat diffuse[] = {0.2f + 0.08f * i, 0.8f - 0.06f * i, 0.5f, 1.0f};
        float a0 = PI * ((float)i / STACKS - 0.5f), a1 = PI * ((float)(i + 1) / STACKS - 0.5f);
        glMaterialfv(GL_FRONT, GL_DIFFUSE, diffuse);
        glBegin(GL_TRIANGLE_STRIP);
        for (int j = 0; j <= SLICES; ++j) {
            float b = 2.0f * PI * (float)j / SLICES;
            glNormal3f(cosf(a1) * cosf(b), sinf(a1), cosf(a1) * sinf(b));
            glVertex3f(0.9f * cosf(a1) * cosf(b), 0.9f * sinf(a1), 0.9f * cosf(a1) * sinf(b));
            glNormal3f(cosf(a0) * cosf(b), sinf(a0), cosf(a0) * sinf(b));
            glVertex3f(0.9f * cosf(a0) * cosf(b), 0.9f * sinf(a0), 0.9f * cosf(a0) * sinf(b));
        }
        glEnd();
    }
    glutSwapBuffers();
}

int main(int argc, char **argv)
{
    const GLfloat specular[] = {0.5f, 0.5f, 0.5f, 1.0f};
    glutInit(&argc, argv);
    glutInitDisplayMode(GLUT_DOUBLE | GLUT_RGB);
    glutInitWindowSize(64, 64);
    glutCreateWindow("many_calls");
    glViewport(0, 0, 64, 64);
    glMaterialfv(GL_FRONT, GL_SPECULAR, specular);
    glMaterialf(GL_FRONT, GL_SHININESS, 20.0f);
    glEnable(GL_LIGHTING);
    glEnable(GL_LIGHT0);
    for (int frame = 0; frame < FRAMES; ++frame)
        display_frame(frame);
    return 0;
}
